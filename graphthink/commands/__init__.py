"""One module per `graphthink` subcommand; each defines `register(subparsers)` setting `run`."""
