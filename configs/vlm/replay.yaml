# Answers from a recorded cassette (see insight.vlm.backends.replay.CassetteRecorder).
type: replay
replay:
  cassette: .insight/cassettes/demo.jsonl
  match: exact
