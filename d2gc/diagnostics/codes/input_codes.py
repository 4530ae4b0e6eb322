"""Codes for reading files: I/O, YAML/JSON syntax, and the safety limits of the loader."""

from d2gc.diagnostics.codes import code

CODES = (
    code("file-not-found", "error", "The file does not exist",
         """A path given on the command line or by an import does not name an existing file
         or folder.""",
         "Check the path; relative paths are taken from the current directory."),
    code("file-unreadable", "error", "The file cannot be read",
         """The operating system refused to read the file (permissions, a folder where a file
         was expected, a device).""",
         "Check that the path names a regular, readable file."),
    code("file-link-refused", "error", "A link in a scanned folder leads outside it",
         """A folder given on the command line (to check, lint, validate or compile) holds a
         symbolic link that resolves outside that folder (ctx.target). d2gc does not follow it: a
         design library from a pull request could otherwise make d2gc show the lines of any file
         the run can read (/proc/self/environ, a credentials file) in its diagnostics. Links that
         stay inside the folder are read; a file named on the command line may be a link.""",
         "Copy the file into the folder, or name it on the command line."),
    code("file-too-large", "error", "The file is larger than d2gc reads",
         """Design, body and program files are small (a full GarmentCode design is about
         20 kB). Larger inputs are refused before parsing so that a runaway generator or a
         wrong path cannot exhaust memory. The message gives the limit (ctx.max, in bytes, in the JSON
         output).""",
         "Split the file, or check that the path names a design, body or program file."),
    code("file-not-text", "error", "The file is not UTF-8 text",
         """The file contains bytes that are not valid UTF-8, or NUL bytes: it is binary data,
         not a YAML, JSON or program file. Text handed to the Python API is refused likewise when
         it holds a lone UTF-16 surrogate (no UTF-8 text can).""",
         "Save the file as UTF-8 text."),
    code("file-empty", "error", "The file is empty",
         """The file holds no document: it is empty or has only whitespace and comments, so
         there is no design or body to read.""",
         "Write a design (top-level key `design:`) or a body (top-level key `body:`)."),
    code("yaml-syntax", "error", "YAML syntax error",
         """The YAML parser could not read the document. The location is where the parser
         noticed the problem, which can be just after the actual mistake (an unclosed quote
         or bracket, a bad indentation).""",
         "Fix the YAML at the location shown; indentation must use spaces."),
    code("json-syntax", "error", "JSON syntax error",
         """The JSON parser could not read the document (a missing comma or quote, a trailing
         comma, a comment).""",
         "Fix the JSON at the location shown."),
    code("input-too-deep", "error", "The document nests too deeply",
         """Mappings and lists are nested deeper than the loader allows (the message gives the
         limit; ctx.max in the JSON output).
         Real designs nest at most five levels; deeper input is refused before it can exhaust
         the stack.""",
         "Flatten the document; a design nests as design > group > parameter."),
    code("input-too-many-nodes", "error", "The document expands to too many values",
         """After expanding YAML aliases the document has more values than the loader allows
         (the message gives the limit; ctx.max in the JSON output). This is how "billion laughs" alias bombs are stopped: each alias counts as
         a full copy of what it refers to.""",
         "Remove the aliases (`*name`) and write values out."),
    code("yaml-unsupported-tag", "error", "YAML tag not allowed",
         """The document uses an explicit YAML tag (such as `!!python/object`) that the safe
         loader does not construct. d2gc never builds objects from tags.""",
         "Remove the tag and write a plain value."),
    code("duplicate-key", "error", "Key given twice",
         """The same key appears twice in one mapping. YAML and JSON parsers silently keep the
         last one, which hides a mistake: whoever wrote the file (often an LLM agent) meant one
         value, and which one is a guess. d2gc refuses the document, as a strict output contract
         should, rather than keep either value; ctx.first_line is the line of the first one.""",
         "Delete one of the two entries."),
    code("key-not-string", "error", "Mapping key is not a string",
         """A mapping key is a number, a boolean, null or a collection; design and body keys
         are names.""",
         "Write the key as a name, e.g. `length:`."),
    code("document-kind-unknown", "error", "Not a design or body document",
         """d2gc tells files apart by their top-level key: `design:` for a design (optionally
         with a `body:` section beside it), `body:` for body measurements. This document has
         neither.""",
         "Put the parameters under a top-level `design:` key, or measurements under `body:`."),
    code("expected-mapping", "error", "A mapping was expected",
         """A group of parameters or measurements (for example `design:`, `design.sleeve:` or
         `body:`) holds a scalar or a list instead of a mapping of names to values.""",
         "Write the group as `name: value` lines indented under it."),
)
