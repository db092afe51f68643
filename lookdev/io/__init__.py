"""Files: image reading and atomic writing, the run cache."""
