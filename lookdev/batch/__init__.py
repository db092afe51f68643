"""Many renders at once: the executor and its workers, comparison sheets."""
