"""The ``railsim`` command line; nothing outside this package imports it."""
