"""The file system boundary: every input file d2gc reads and every output file it writes.

``reading`` reads (regular files only, size checked before reading, links in scanned folders
confined to the folder, never a system pseudo-file) and ``writing`` writes (names sanitised,
paths confined to the output folder, never over an input, atomic). Both raise
:class:`~d2gc.files.reading.FileRefused`, which carries the diagnostic code the caller
reports; this package imports nothing else of d2gc, so every stage may use it.
"""
