"""A camera's stream as the dataset stores it: an mp4 with lerobot's encoder settings and its
per-episode image stats.

Made where a file is decoded and cached with it (`insight.ingest.cache`): a cold ingest then
encodes one file's videos (PyAV releases the GIL) while the next file's MCAP parsing (which holds
it) runs beside, instead of parsing every file with one core busy before encoding the first, and a
re-ingest of cached files encodes nothing.
"""

from __future__ import annotations

import io
from dataclasses import asdict, dataclass
from fractions import Fraction

import numpy as np

from insight.ingest.stats import image_stats


@dataclass
class CameraMedia:
    video: bytes  # one episode's mp4
    stats: dict[str, np.ndarray]  # lerobot's per-episode stats of the video feature


def encoder_settings() -> dict:
    """lerobot's default RGB encoder settings (part of the cache key: the videos depend on them)."""
    from lerobot.configs import rgb_encoder_defaults

    return asdict(rgb_encoder_defaults())


def encode_video(frames: np.ndarray, fps: int) -> bytes:
    """(N, H, W, 3) uint8 frames as an mp4, as lerobot's streaming encoder writes it (same codec
    options, pts)."""
    import av
    from lerobot.configs import rgb_encoder_defaults

    encoder = rgb_encoder_defaults()
    buf = io.BytesIO()
    with av.open(buf, "w", format="mp4") as out:
        stream = out.add_stream(
            encoder.vcodec, fps, options=encoder.get_codec_options(as_strings=True)
        )
        stream.pix_fmt = encoder.pix_fmt
        stream.height, stream.width = frames.shape[1:3]
        stream.time_base = Fraction(1, fps)
        for k, img in enumerate(frames):
            frame = av.VideoFrame.from_ndarray(img, format="rgb24")
            frame.pts, frame.time_base = k, Fraction(1, fps)
            out.mux(stream.encode(frame))
        out.mux(stream.encode())
    return buf.getvalue()


def camera_media(frames: np.ndarray, fps: int) -> CameraMedia:
    return CameraMedia(encode_video(frames, fps), image_stats(frames))
