"""Task definitions (YAML), their predicate/gap/script libraries and the registry."""
