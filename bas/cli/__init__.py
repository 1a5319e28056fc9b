"""Command-line programs: thin layers that parse arguments, call the library and report."""
