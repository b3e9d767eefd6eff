"""VLM backends; each registers itself with `insight.vlm.registry` on import."""
