# Prefect's ThreadPoolTaskRunner in the flow's process (max_workers: null = Prefect's default)
type: default
max_workers: null
