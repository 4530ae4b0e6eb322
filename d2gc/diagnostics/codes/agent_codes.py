"""Codes for the design agents: model backends, answers, and the question and repair loops."""

from d2gc.diagnostics.codes import code

CODES = (
    code("agent-backend-unknown", "error", "Unknown model backend",
         """The backend named (``--backend``) is not one of those d2gc registers
         (d2gc/agents/backends: scripted, openai, local, projector), or its module is not
         installed.""",
         "Choose one of the backends `d2gc design --help` lists."),
    code("agent-backend-unavailable", "error", "The model backend cannot be loaded",
         """The backend is registered but cannot start here: an optional dependency is missing
         (install the extra the message names), a model file is absent, or its options are
         malformed.""",
         "Install the extra the message names, or choose another backend."),
    code("agent-script-unexpected-request", "error", "The scripted backend has no reply for this request",
         """The scripted backend replays canned replies keyed by request (a hash of the request,
         or a matcher on its last user message and answer schema). This request matched none of
         them, so the conversation went somewhere the script did not foresee (a changed prompt, a
         re-ask the script did not expect). ctx.key is the request's hash, to add to the script.""",
         "Add a reply for this request to the script (its key is in the message)."),
    code("agent-script-malformed", "error", "The reply script is malformed",
         """A reply script is a list of entries, each with a reply (``text`` or ``value``) and a
         way to match requests (``key``, ``contains``, ``schema_name``); this one is not.""",
         "Give each entry `reply` and at least one of `key`, `contains`, `schema_name`."),
    code("agent-images-ignored", "warning", "The backend cannot see the images given",
         """Images were given (``--image``), but the backend that answers takes words only (the
         local model, the projector, the lookup), so the design comes from the description alone.
         ctx.count is the number of images left out.""",
         "Choose a backend that takes images (an OpenAI-compatible vision model: --backend openai), or describe the garment in words."),
    code("agent-prompt-too-long", "error", "The prompt does not fit the model's context",
         """The local model reads a bounded number of tokens (its context), prompt and reply
         together; this prompt with the reply's token budget is longer. Nothing is cut off
         silently: the request is refused.""",
         "Ask fewer questions in one request, or lower the reply's token budget."),
    code("agent-answer-invalid", "warning", "Some of a model's answers are missing or not one of the options",
         """Questions of the design questionnaire got no answer, or an answer that is not one of
         their labels (or ``unsure``); ctx.problems says what was wrong with each (ctx.params lists
         them). They are asked again (at most twice); an answer still missing after that takes the
         parameter's default, and agent-answer-defaulted says so.""",
         "Nothing to do: the question is asked again, then the default is used."),
    code("agent-answer-defaulted", "info", "Parameters took their defaults after the questions",
         """The model answered ``unsure``, or gave no valid answer in the rounds allowed, so these
         parameters keep their default values (never random ones). ctx.params names them,
         ctx.reasons gives ``unsure`` or ``no-valid-answer`` for each, ctx.values the defaults.""",
         "Answer the question in a follow-up edit (`d2gc edit`) if the default is wrong."),
    code("agent-reply-not-json", "warning", "A model's reply is not the JSON asked for",
         """The reply should be a JSON object following the answer schema; it could not be read as
         one. Every question in it counts as unanswered and is asked again.""",
         "Use a backend with structured output (the schema is sent with each request)."),
    code("agent-edit-nothing-named", "warning", "The edit instruction changes nothing",
         """No words of the instruction match a parameter the design's garment uses, or the
         parameters it names are already where it asks (a sleeve at its longest label made
         "longer"; ctx.notes says which), and the model (if any) proposed no change: the design is
         written unchanged.""",
         "Name the part and the change (\"longer sleeves\", \"add a hood\", \"a shorter skirt\")."),
    # the OpenAI-compatible HTTP backend (d2gc/agents/backends/openai.py)
    code("agent-backend-unauthorized", "error", "The model server refused the API key",
         """The server answered HTTP 401 (no key, or a key it does not know) or 403 (a key that may
         not use this model or endpoint). The key comes from the option ``api_key``, else
         D2GC_API_KEY, else OPENAI_API_KEY; it never appears in a message.""",
         "Set D2GC_API_KEY or OPENAI_API_KEY to a key the server accepts."),
    code("agent-backend-not-found", "error", "The model server has no such model or endpoint",
         """The server answered HTTP 404: the model named (``--model``, D2GC_MODEL, OPENAI_MODEL)
         is not one it serves, or the base URL does not lead to ``/v1/chat/completions``.""",
         "Check --model against the server's /v1/models, and --base-url (it ends in /v1)."),
    code("agent-backend-rate-limited", "error", "The model server is rate-limiting",
         """The server answered HTTP 429 on every attempt. The backend retried with exponential
         backoff and waited as long as each Retry-After asked (up to the option
         ``max_retry_after_s``); a 429 that says the account's quota is spent is not retried.""",
         "Wait and try again, raise the option `retries`, or check the account's quota."),
    code("agent-backend-server-error", "error", "The model server failed",
         """The server answered HTTP 5xx (or 408/409) on every attempt, retried with exponential
         backoff and jitter.""",
         "Try again later, or read the server's log."),
    code("agent-backend-bad-request", "error", "The model server refused the request as malformed",
         """The server answered HTTP 400 or 422, or the request had images and the backend was set
         up without them. Servers differ in what they take: the hint names the option that
         adapts the request (``token_field``, ``structured``, ``send_temperature``, ``images``).""",
         "Set the backend option the hint names."),
    code("agent-backend-unreachable", "error", "The model server cannot be reached",
         """No connection could be made (no server listening, an unknown host) or it dropped, on
         every attempt. The base URL comes from ``--base-url``, else D2GC_BASE_URL, else
         OPENAI_BASE_URL, else OpenAI's.""",
         "Start the server, or point --base-url (D2GC_BASE_URL) at it."),
    code("agent-backend-timeout", "error", "The model server did not answer in time",
         """No complete reply came within the option ``timeout_s`` (each attempt), on every
         attempt.""",
         "Raise the option `timeout_s`, ask for fewer tokens, or use a faster model."),
    code("agent-backend-bad-reply", "error", "The model server's reply is not a chat completion",
         """The reply is not JSON, has no ``choices[0].message`` with text, or is larger than 32 MiB:
         the base URL leads somewhere that is not an OpenAI-compatible chat-completions
         server. (A reply whose text is not the JSON asked for is the model's answer, not this
         error: the question flow asks again.)""",
         "Check that --base-url points at an OpenAI-compatible server."),
    code("agent-backend-refused", "error", "The model refused to answer",
         """The server's reply carries a refusal (OpenAI's ``message.refusal``) instead of an
         answer; it is not retried.""",
         "Rephrase the description or the instruction."),
)
