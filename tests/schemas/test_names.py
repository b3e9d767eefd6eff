"""Dataset names and the one slug helper behind artifact keys, run and file names."""

from __future__ import annotations

import pytest

from insight.schemas.dataset import check_name, slug


@pytest.mark.parametrize(
    ("text", "kwargs", "want"),
    [
        ("Flip the Block!", {}, "flip-the-block"),
        ("--a b--", {}, "a-b"),
        ("@@@", {"default": "demo"}, "demo"),
        ("Move gripper to the block", {"sep": "_", "max_len": 10}, "move_gripp"),
        (
            "v1|git:abc+dirty",
            {"keep": "A-Za-z0-9._-", "lower": False, "strip": False},
            "v1-git-abc-dirty",
        ),
        ("Pick_Place-v2", {"keep": r"a-z0-9_\-"}, "pick_place-v2"),
    ],
)
def test_slug(text, kwargs, want):
    assert slug(text, **kwargs) == want


def test_a_slug_with_the_name_alphabet_is_a_valid_name():
    assert (
        check_name(slug("Drawer Close (sim)", keep=r"a-z0-9_\-", max_len=64)) == "drawer-close-sim"
    )
    with pytest.raises(ValueError, match="malformed dataset name"):
        check_name("Drawer Close")
