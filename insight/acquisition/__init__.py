"""Stage 2: VLM-guided acquisition of missing primitives (gaps), trial by trial."""
