"""Issue 20, finding 8: `insight train --out` is checked before anything is written or removed."""

from __future__ import annotations

import pytest

from insight.policy.training import train


@pytest.mark.parametrize("out", ["../../escape", "a/b", "ok\n", "/abs"])
def test_bad_out_is_refused_before_any_write(tiny_dataset, tmp_store, tmp_path, out):
    (tmp_path / "escape-keep").mkdir()
    with pytest.raises(ValueError, match="malformed dataset name"):
        train(tiny_dataset, "cpu-small", steps=1, out=out, store=tmp_store)
    assert not (tmp_store.root / "runs").exists()
    assert [p.name for p in tmp_path.iterdir()] == ["escape-keep"]  # the store was not even created
