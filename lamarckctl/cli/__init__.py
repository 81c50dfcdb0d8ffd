"""The command line: a Typer app, one module per command group; the only code that prints."""
