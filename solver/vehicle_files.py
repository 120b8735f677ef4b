"""Vehicles from users' own files: generated once into a cache keyed by their content, then run like
the built-in ones.

A vehicle file is a Python file that builds its model from the component library
(``railsim.model.components``, ``railsim.model.assembly``; docs/guide/your-own-vehicle.md):
it defines ``build(name)`` returning a ``VehicleModel``, a one-line ``TITLE``, and may declare
its own parameters (``PARAMETERS``: name -> (unit, kind, description)) and further forms
(``VARIANTS``, ``TITLES``) as the built-in vehicles do. Its parameter set is the TOML file beside it
(``coach.py`` -> ``coach.toml``).

`load_file` derives the vehicle's equations and writes their code (each form) into
``ROOT/<name>-<key>/``; the forms on contact tables, whose two contact points per wheel take minutes
to derive, follow on their first use (`generate_deferred`) into its subfolder ``contact/``. The key
is the sha256 of the file, the vehicle's name,
railsim's ``model/`` and ``codegen/`` and the sympy version: an edit of any of them means a new
folder, so the generated code is never stale, and two files of one name never collide. ROOT is the
first writable of ``$RAILSIM_CACHE_DIR``, ``$XDG_CACHE_HOME`` (or ``~/.cache``)``/railsim/vehicles``
and the temporary folder; never the installed package. A folder appears complete or not at all.

A package may ship vehicles through the entry point group ``railsim.vehicles`` (name = module): each
is found by its name (`entry_point_vehicles`), its module's file generated the same way.
"""

import hashlib
import importlib.metadata
import importlib.util
import json
import os
import re
import shutil
import sys
import tempfile
import time
import traceback
from pathlib import Path

from railsim.errors import RailsimInputError
from railsim.layout import DEFERRED, MANIFEST, add_generated, check_name_free
from railsim.model.vehicles import CONTACT

ENTRY_POINTS = "railsim.vehicles"
NAME = re.compile(r"[a-z][a-z0-9]*(-[a-z0-9]+)*")


def _sources():
    """railsim's ``model/`` and ``codegen/`` folders (beside the package in a source tree, inside it
    in a wheel)."""
    return [Path(importlib.util.find_spec(f"railsim.{name}").submodule_search_locations[0]) for name in
            ("model", "codegen")]


def content_key(path, name, extra_files=()):
    """sha256 (hex) of a vehicle file, its name, railsim's ``model/`` and ``codegen/`` sources and the
    sympy version: what its generated code depends on.

    Parameters
    ----------
    path : Path
        The vehicle file.
    name : str
    extra_files : sequence of Path
        Further files its code depends on (an entry point's package).
    """
    from railsim.codegen.hashing import source_hash

    digest = hashlib.sha256(f"vehicle {name}\0sympy {importlib.metadata.version('sympy')}\0".encode())
    for file in (path, *sorted(extra_files)):
        digest.update(Path(file).read_bytes() + b"\0")
    for folder in _sources():
        digest.update(source_hash(folder).encode())
    return digest.hexdigest()


def cache_roots():
    """Where generated vehicles may go, in order of preference (list of Path)."""
    roots = [Path(os.environ["RAILSIM_CACHE_DIR"]) / "vehicles"] if os.environ.get("RAILSIM_CACHE_DIR") else []
    roots.append(Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "railsim" / "vehicles")
    uid = os.getuid() if hasattr(os, "getuid") else 0
    roots.append(Path(tempfile.gettempdir()) / f"railsim-vehicles-{uid}")
    return roots


def _writable_root():
    from railsim.numba_cache import writable

    roots = cache_roots()
    for root in roots:
        if not writable(root):
            continue
        if root != roots[0]:
            print(f"railsim: notice: {roots[0]} is not writable; generated vehicles go to {root} "
                  "(set RAILSIM_CACHE_DIR to choose)", file=sys.stderr, flush=True)
        return root
    raise RailsimInputError(f"no writable folder for generated vehicles (tried {', '.join(map(str, roots))}); "
                            "set RAILSIM_CACHE_DIR to a writable folder", "RAILSIM_CACHE_DIR")


def check_name(name, path):
    """A vehicle name: lower-case words joined by ``-`` (``my-coach``), not ending in ``-contact``."""
    if not isinstance(name, str) or not NAME.fullmatch(name) or name.endswith(CONTACT):
        raise RailsimInputError(f"vehicle name {name!r} (of {path}): expected lower-case letters and digits in "
                                "words joined by '-', e.g. my-coach, not ending in '-contact'; rename the file (or name=...)",
                                "name")
    return name


def _check_file(path):
    path = Path(path).expanduser()
    if path.suffix != ".py":
        raise RailsimInputError(f"vehicle file '{path}': expected a Python file (.py) that builds the vehicle from "
                                "railsim.model.components", "path")
    if not path.is_file():
        raise RailsimInputError(f"vehicle file '{path}' does not exist; give the path of a .py file", "path")
    return path.resolve()


def load_file(path, name=None, extra_files=(), say=None):
    """The vehicle of a user's file, generated on its first use (and after any edit), made known to
    this process (``railsim.layout.add_generated``).

    Parameters
    ----------
    path : str or Path
        The vehicle file (.py).
    name : str, optional
        Its name (default: the file's stem, ``_`` as ``-``).
    extra_files : sequence of Path
        Further files its content key covers (an entry point's package modules).
    say : callable, optional
        Reports on generation, one line each (default: stderr).

    Returns
    -------
    str
        The vehicle's name.

    Raises
    ------
    RailsimInputError
        A missing or malformed file, naming it and the line where Python gives one; nothing is
        written to the cache then.
    """
    path = _check_file(path)
    name = check_name(path.stem.replace("_", "-") if name is None else name, path)
    key = content_key(path, name, extra_files)
    folder_name = f"{name}-{key[:16]}"
    cached = next((root / folder_name for root in cache_roots() if (root / folder_name / MANIFEST).is_file()), None)
    check_name_free(name, path, cached)
    if cached is not None:
        return add_generated(cached, path)
    say = say or _say
    start = time.perf_counter()
    folder = _generate(path, name, key, folder_name, extra_files, say)
    say(f"railsim: generated vehicle '{name}' in {time.perf_counter() - start:.1f} s, cached in {folder}")
    return add_generated(folder, path)


def _say(text):
    print(text, file=sys.stderr, flush=True)


def generate_deferred(form, say=None):
    """Derive the forms on contact tables of a vehicle from a user's file into its folder's
    ``contact/`` (written whole or not at all), on the first use of one of them (``form``).

    Raises
    ------
    RailsimInputError
        If the file has changed since this process loaded the vehicle (its generated code would not be
        the loaded version's), or the vehicle's folder is not writable.
    """
    from railsim.codegen.generate import write
    from railsim.layout import from_file

    entry = from_file(form)
    folder = entry["folder"]
    if (folder / MANIFEST).is_file():
        return folder
    main = folder.parent
    manifest = json.loads((main / MANIFEST).read_text())
    path, name, key = Path(entry["file"]), entry["base"], entry["key"]
    if not path.is_file() or content_key(path, name, [Path(f) for f in manifest["extra_files"]]) != key:
        raise RailsimInputError(f"{path} has changed since this process loaded its vehicle '{name}'; a process runs "
                                f"one version of a vehicle: start a new one to run the edited file ({form})", "vehicle")
    forms = list(manifest["deferred"])
    say = say or _say
    say(f"railsim: generating {', '.join(forms)} of vehicle '{name}' (its first run on contact tables: two contact "
        "points per wheel, some minutes; then cached)")
    start = time.perf_counter()
    _register(path, name, key)
    try:
        staging = Path(tempfile.mkdtemp(prefix=f".{DEFERRED}.", dir=main))
    except OSError as exc:
        raise RailsimInputError(f"cannot write the contact forms of vehicle '{name}' into {main} ({exc.strerror}); "
                                "set RAILSIM_CACHE_DIR to a writable folder", "RAILSIM_CACHE_DIR") from None
    try:
        write(staging, vehicles=forms, everything=True, initializer=_register, initargs=(str(path), name, key))
        (staging / MANIFEST).write_text(json.dumps({"name": name, "key": key, "forms": forms}, indent=2) + "\n")
        _publish(staging, folder)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    say(f"railsim: generated {', '.join(forms)} in {time.perf_counter() - start:.1f} s, cached in {folder}")
    return folder


def _publish(staging, folder):
    """Rename the complete ``staging`` to ``folder``; another process may just have written the same."""
    try:
        staging.rename(folder)
    except OSError:  # same key, same content
        if not (folder / MANIFEST).is_file():
            raise


def _user_error(exc, path):
    """A RailsimInputError for an exception raised by a user's file: the file, the line, the message."""
    line = getattr(exc, "lineno", None) if isinstance(exc, SyntaxError) and exc.filename == str(path) else None
    for frame in traceback.extract_tb(exc.__traceback__):
        if frame.filename == str(path):
            line = frame.lineno
    text = exc.args[0] if isinstance(exc, KeyError) and exc.args else (exc.msg if isinstance(exc, SyntaxError)
                                                                      else str(exc))
    where = f"{path}, line {line}" if line else str(path)
    return RailsimInputError(f"vehicle file {where}: {type(exc).__name__}: {text}", "path")


def _execute(path, name):
    """The user's file executed as a module (not added to sys.modules: it is not importable)."""
    spec = importlib.util.spec_from_file_location(f"railsim_vehicle_file_{name.replace('-', '_')}", path)
    module = importlib.util.module_from_spec(spec)
    try:
        spec.loader.exec_module(module)
    except Exception as exc:  # a user's code: any error is theirs, reported with its line
        raise _user_error(exc, path) from None
    return module


def _check_definition(module, path):
    """Refuse a module that is not a vehicle file: its ``build``, ``TITLE``, ``PARAMETERS``, ``VARIANTS``."""
    from railsim.model.parameters import KIND_RANGES, PARAMETERS

    if not callable(getattr(module, "build", None)):
        raise RailsimInputError(f"{path} is not a vehicle file: it defines no build(name) returning the vehicle's "
                                "model (railsim.model.assembly.assemble; docs/guide/your-own-vehicle.md)", "path")
    if not isinstance(getattr(module, "TITLE", None), str):
        raise RailsimInputError(f"{path}: expected TITLE = \"...\", one line describing the vehicle", "path")
    declared = getattr(module, "PARAMETERS", {})
    problems = [] if isinstance(declared, dict) else [f"PARAMETERS = {declared!r} is not a dict"]
    for pname, entry in (declared.items() if not problems else ()):
        ok = (isinstance(pname, str) and pname.isidentifier() and isinstance(entry, tuple) and len(entry) == 3
              and all(isinstance(x, str) for x in entry) and entry[1] in KIND_RANGES)
        if not ok:
            problems.append(f"PARAMETERS[{pname!r}] = {entry!r}: expected (unit, kind, description), the kind one "
                            f"of {', '.join(KIND_RANGES)}")
        elif pname in PARAMETERS and PARAMETERS[pname] != entry:
            problems.append(f"PARAMETERS declares '{pname}', a parameter of railsim's own ({PARAMETERS[pname][2]}); "
                            "use it as it is (leave it out of PARAMETERS) or give yours another name")
    variants = getattr(module, "VARIANTS", {})
    if not isinstance(variants, dict) or not all(isinstance(v, tuple) for v in variants.values()):
        problems.append(f"VARIANTS = {variants!r}: expected form name -> tuple of the parameters that select it")
    if problems:
        raise RailsimInputError(f"{path}: " + "; ".join(problems), "path")


def _register(path, name, key):
    """Make the user's file known to the generator (``model.vehicles``, ``codegen``) in this process;
    the module."""
    from railsim.codegen.generate import set_file_hash
    from railsim.model.vehicles import add_file_vehicle, forms

    module = _execute(path, name)
    _check_definition(module, path)
    add_file_vehicle(name, module)
    for form in (name, *forms(name)):
        set_file_hash(form, key)
    return module


def _generate(path, name, key, folder_name, extra_files, say):
    """Check the user's file, then derive its vehicle's forms into ``folder_name`` of the cache,
    written whole or not at all; the folder. The forms on contact tables are only checked and
    summarised (`deferred_summary`): `generate_deferred` derives them on their first use."""
    from railsim.codegen.generate import write
    from railsim.model.assembly import VehicleModel
    from railsim.model.vehicles import build_model, forms as further_forms

    module = _register(path, name, key)
    forms = [name, *further_forms(name)]
    models = {}
    for form in forms:  # the user's errors here, in this process, with their line: not in a worker
        try:
            models[form] = build_model(form)
        except Exception as exc:  # a user's code: any error is theirs
            raise _user_error(exc, path) from None
        if not isinstance(models[form], VehicleModel):
            raise RailsimInputError(f"{path}: build({form!r}) returned {type(models[form]).__name__}; expected the "
                                    "VehicleModel of railsim.model.assembly.assemble", "path")
    now = [form for form in forms if not form.endswith(CONTACT)]
    say(f"railsim: generating vehicle '{name}' from {path} (its first use, or the file or railsim changed): "
        f"deriving the equations of {', '.join(now)}, some seconds each (the forms on contact tables on their first run)")
    folder = _writable_root() / folder_name
    staging = Path(tempfile.mkdtemp(prefix=f".{folder.name}.", dir=folder.parent))
    try:
        write(staging, vehicles=now, everything=True, initializer=_register, initargs=(path, name, key))
        base_title = json.loads((staging / f"{name.replace('-', '_')}.json").read_text())["title"]
        deferred = {form: deferred_summary(models[form], module) for form in forms if form not in now}
        manifest = {"name": name, "key": key, "forms": forms, "title": base_title, "file": str(path),
                    "deferred": deferred, "extra_files": sorted(map(str, extra_files))}
        (staging / MANIFEST).write_text(json.dumps(manifest, indent=2) + "\n")
        _publish(staging, folder)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return folder


def deferred_summary(model, module):
    """What is known of a form before its code is derived, from its symbolic model: its ``title``, its
    ``internal`` coordinates, and ``parameter_vector``, the declared parameters its energies, forces and
    nonlinear terms hold (in the order of the sidecar's; a superset of the generated vector's, which
    leaves out those the equations cancel)."""
    from railsim.model.parameters import PARAMETERS
    from railsim.model.vehicles import title

    held = set().union(*(expr.free_symbols for expr in (model.kinetic_energy, model.potential_energy,
                                                       model.dissipation, model.generalized_forces,
                                                       *model.nonlinear_terms.values())))
    declared = {**PARAMETERS, **getattr(module, "PARAMETERS", {})}
    return {"title": title(model.name), "internal": [str(z.func) for z in model.internal],
            "parameter_vector": [name for name in declared if model.parameters[name] in held]}


def entry_point_vehicles():
    """The vehicles packages register (entry point group ``railsim.vehicles``): name -> entry point."""
    return {point.name: point for point in importlib.metadata.entry_points(group=ENTRY_POINTS)}


def load_entry_point(name):
    """The vehicle a package registers as ``name``, generated as a file is (`load_file`); None if no
    package registers one of that name."""
    point = entry_point_vehicles().get(name)
    if point is None:
        return None
    spec = importlib.util.find_spec(point.value)
    if spec is None or spec.origin is None:
        raise RailsimInputError(f"entry point {ENTRY_POINTS} '{name}' = '{point.value}': no such module", "vehicle")
    package = Path(spec.origin).parent
    return load_file(spec.origin, name, [p for p in package.rglob("*.py") if p != Path(spec.origin)])
