"""Screenshot tests: image comparison, suites, their runner, reports and the pytest plugin."""
