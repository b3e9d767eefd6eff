# Any chat-completions server: a local vLLM/Ollama/LM Studio serving a Qwen-VL-class model.
# For api.openai.com drop base_url and set $OPENAI_API_KEY.
type: openai
model: Qwen/Qwen2.5-VL-7B-Instruct
base_url: http://127.0.0.1:8000/v1
api_key_env: OPENAI_API_KEY
timeout_s: 120
temperature: 0.0
json_mode: true
image_format: jpeg
retry: {max_retries: 4, backoff_s: 1.0, max_backoff_s: 30, max_repairs: 2}
bounds: {max_translation_m: 0.3, max_rotation_deg: 270}
completion: {consecutive: 2, check_every: 5, warmup_steps: 10}
