"""The steerable policy: train on primitive-labelled data, run primitives with learned
termination."""
