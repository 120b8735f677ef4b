"""``railsim generate``: a vehicle of your own from its file, or the built-in models after an edit."""

import click

from railsim.errors import RailsimInputError
from railsim.model.vehicles import CONTACT


@click.command("generate")
@click.argument("path", required=False, metavar="[FILE.py]")
@click.option("--name", default=None, help="The vehicle's name. Default: the file's name (my_coach.py: my-coach).")
@click.option("--all", "everything", is_flag=True, help="Without FILE: derive every built-in model, not only those "
                                                       "whose sources changed.")
@click.option("--contact", is_flag=True, help="With FILE: derive its forms on contact tables now too (otherwise on "
                                              "their first run, in some minutes).")
def generate(path, name, everything, contact):
    """Derive a vehicle's equations of motion and write their compiled code.

    With FILE.py, the vehicle of your own file (built from railsim.model.components; its parameter set is
    the TOML beside it): generated into the user cache, keyed by the file's content, and reused until
    the file (or railsim) changes. `--model FILE.py` on any command does the same on first use. Its
    forms on contact tables (two contact points per wheel: minutes) are derived on their first run, or
    now with --contact.
    Without FILE, in a source checkout: the built-in models whose sources in model/ or codegen/ changed
    (make generate).
    """
    if path is None:
        if name is not None or contact:
            flag = "--name" if name is not None else "--contact"
            raise RailsimInputError(f"{flag} is for the vehicle of a FILE.py; give the file", flag)
        return _builtin(everything)
    if everything:
        raise RailsimInputError("--all regenerates the built-in models; leave out FILE.py, or --all", "--all")
    from railsim.layout import from_file, generated, pending
    from railsim.vehicle import Vehicle

    vehicle = Vehicle.from_file(path, name)
    for form in vehicle.forms if contact else ():
        if form.endswith(CONTACT):
            generated(form)
    forms = ", ".join(form for form in vehicle.forms)
    click.echo(f"{vehicle}: {vehicle.title}")
    click.echo(f"  {vehicle.n_coordinates} coordinates: {', '.join(vehicle.coordinates)}")
    click.echo(f"  further forms: {forms}")
    click.echo(f"  generated code: {from_file(vehicle)['folder']}")
    later = [form for form in vehicle.forms if pending(form)]
    if later:
        click.echo(f"  derived on their first run (or now: --contact): {', '.join(later)}")
    click.echo(f"  parameter set: {(vehicle.parameter_sets or ('none',))[0]}")
    click.echo(f"  run it: railsim critical-speed --linear --model {path}")


def _builtin(everything):
    from railsim.codegen.__main__ import main
    from railsim.codegen.generate import ROOT

    folder = ROOT / "generated"
    if not (ROOT / "pyproject.toml").is_file() or not folder.is_dir():
        raise RailsimInputError(f"the built-in models are generated when railsim is built; {folder} is not "
                                "a source checkout's: give a vehicle file of your own (railsim generate FILE.py)")
    main(["--all"] if everything else [])  # make generate
