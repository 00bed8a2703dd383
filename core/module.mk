# core/: the shared library (libcore.a) and finesse-convert.
core_STAGES := settings convert
