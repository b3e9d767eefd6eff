"""A tiny SmolVLM backbone (config + byte-level BPE tokenizer + processor) built locally.

SmolVLA loads its VLM by name through `AutoConfig`/`AutoProcessor`; with `load_vlm_weights=False`
only the config and processor files are read, so a small directory built here lets SmolVLA train
from random init with no hub access.
"""

from __future__ import annotations

import json
from pathlib import Path

from insight.config import config_hash

SPECIAL_TOKENS = (
    "<|im_start|>",
    "<end_of_utterance>",
    "<fake_token_around_image>",
    "<image>",
    "<global-img>",
    "<pad>",
)


def backbone_dir(cache_root: Path, dims: dict) -> Path:
    """Build (once) and return the backbone directory for `dims` under `cache_root`."""
    target = Path(cache_root) / f"smolvlm-tiny-{config_hash(dims)}"
    if (target / "done").is_file():
        return target
    tmp = target.with_name(target.name + ".tmp")
    tmp.mkdir(parents=True, exist_ok=True)
    _write(tmp, dims)
    (tmp / "done").write_text(json.dumps(dims))
    if target.exists():  # another process finished first
        return target
    tmp.rename(target)
    return target


def _write(path: Path, dims: dict) -> None:
    from tokenizers import Tokenizer, decoders, models, pre_tokenizers
    from transformers import PreTrainedTokenizerFast, SmolVLMConfig, SmolVLMProcessor
    from transformers.models.smolvlm.image_processing_smolvlm import SmolVLMImageProcessor
    from transformers.models.smolvlm.video_processing_smolvlm import SmolVLMVideoProcessor

    byte_vocab = {ch: i for i, ch in enumerate(sorted(pre_tokenizers.ByteLevel.alphabet()))}
    core = Tokenizer(models.BPE(vocab=byte_vocab, merges=[]))  # no merges: one token per byte
    core.pre_tokenizer = pre_tokenizers.ByteLevel(add_prefix_space=False)
    core.decoder = decoders.ByteLevel()
    tok = PreTrainedTokenizerFast(
        tokenizer_object=core,
        pad_token="<pad>",
        bos_token="<|im_start|>",
        eos_token="<end_of_utterance>",
        extra_special_tokens={
            "fake_image_token": "<fake_token_around_image>",
            "image_token": "<image>",
            "global_image_token": "<global-img>",
            "end_of_utterance_token": "<end_of_utterance>",
        },
    )
    tok.add_special_tokens({"additional_special_tokens": list(SPECIAL_TOKENS)})
    hidden, img = dims["hidden_size"], dims["image_size"]
    cfg = SmolVLMConfig(  # type: ignore[call-arg]  # a @strict dataclass: opaque to mypy
        text_config=dict(
            model_type="llama",
            vocab_size=len(tok),
            hidden_size=hidden,
            intermediate_size=hidden * 4,
            num_hidden_layers=dims["num_layers"],
            num_attention_heads=dims["num_heads"],
            num_key_value_heads=dims["num_heads"],
            head_dim=hidden // dims["num_heads"],
            max_position_embeddings=2048,
            pad_token_id=tok.pad_token_id,
        ),
        vision_config=dict(
            hidden_size=dims["vision_hidden_size"],
            intermediate_size=dims["vision_hidden_size"] * 4,
            num_hidden_layers=dims["vision_layers"],
            num_attention_heads=dims["num_heads"],
            image_size=img,
            patch_size=dims["patch_size"],
        ),
        scale_factor=dims["scale_factor"],
        image_token_id=tok.convert_tokens_to_ids("<image>"),
        vocab_size=len(tok),
        pad_token_id=tok.pad_token_id,
    )
    cfg.save_pretrained(path)
    image_processor = SmolVLMImageProcessor(
        do_resize=True,
        size={"longest_edge": img},
        max_image_size={"longest_edge": img},
        do_image_splitting=False,
    )
    seq_len = (img // dims["patch_size"]) ** 2 // dims["scale_factor"] ** 2
    SmolVLMProcessor(
        image_processor=image_processor,
        tokenizer=tok,
        video_processor=SmolVLMVideoProcessor(),
        image_seq_len=seq_len,
    ).save_pretrained(path)
