# Hosted Gemini (the paper's choice). Key from $GEMINI_API_KEY.
type: gemini
model: gemini-3-flash-preview
api_key_env: GEMINI_API_KEY
timeout_s: 60
temperature: 0.0
json_mode: true
retry: {max_retries: 4, backoff_s: 1.0, max_backoff_s: 30, max_repairs: 2}
bounds: {max_translation_m: 0.3, max_rotation_deg: 270}
pricing: {input_per_mtok: 0.5, output_per_mtok: 3.0}
completion: {consecutive: 2, check_every: 5, warmup_steps: 10}
