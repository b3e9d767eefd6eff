"""The `insight` command line."""
