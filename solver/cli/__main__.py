"""``python -m railsim.cli``: the command line."""

from railsim.cli.main import main

main()
