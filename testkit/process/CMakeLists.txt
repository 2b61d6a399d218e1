# Child processes that a test or a bench started: stopped by their own pid, even on failure.
tlqr_add_library(tlqr_process LAYER process SOURCES child_process.cpp INTERNAL)
