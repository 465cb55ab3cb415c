"""Workflow configurations that state only what differs from another one (``extends:``).

A config file may name a base file, ``extends: config.yaml`` (relative to its own
folder). The base is read first (it may extend another), then the file is merged
into it: mappings merge key by key, everything else (lists, strings, numbers)
replaces the base's value, and a key set to ``null`` removes the base's entry. So
``config/paper.yaml`` lists the paper's sizes, lengths and sweep points and inherits
everything else from ``config/config.yaml``: a key added to the default reaches it.

Every default is written once. A default only the workflow knows is the schema's ``default:``
(workflow/schemas/config.schema.yaml); a default the code needs too (a scene's, an
estimator's, a command's) is the code's constant, and the schema names it with
``default_from: granular.estimators.wallfit.FIT_WINDOW`` (:func:`load_schema` puts the value in).
``load`` fills them in as the Snakefile's validation does, so code that reads a loaded
config indexes ``config["cooling"]["r"]`` and never repeats a default.
"""
from __future__ import annotations

import copy
import functools
import importlib
import os

import yaml

EXTENDS = "extends"

#: the workflow's configuration schema (structure, types and every default)
SCHEMA = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", "..", "..", "workflow", "schemas",
                                       "config.schema.yaml"))
#: the schema keyword that names a default held by the code (a dotted name, :func:`code_value`)
DEFAULT_FROM = "default_from"
#: the schema's decimal strings (sweep values that name files): a code default there is written as one
DECIMAL = "#/$defs/decimal"


class ConfigInheritanceError(ValueError):
    """A base config is missing or the chain of ``extends`` loops."""


def merge(base, over):
    """``over`` merged into a copy of ``base`` (mappings recursively; None deletes; else replaces)."""
    out = copy.deepcopy(base)
    for key, value in over.items():
        if value is None:
            out.pop(key, None)
        elif isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


class ConfigFileError(ValueError):
    """A config file cannot be read or is not valid YAML; the message names the file and the line."""


def _read(path):
    """The mapping in the YAML file ``path``; ConfigFileError naming the file, line and column of a
    syntax error, or a file that is missing or holds no mapping."""
    try:
        with open(path) as fh:
            data = yaml.safe_load(fh) or {}
    except OSError as e:
        raise ConfigFileError(f"config error: {path}: cannot be read ({e.strerror})") from None
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f"{path}:{mark.line + 1}:{mark.column + 1}" if mark is not None else str(path)
        problem = getattr(e, "problem", None) or str(e).splitlines()[0]
        raise ConfigFileError(f"config error: {where}: not valid YAML ({problem})") from None
    if not isinstance(data, dict):
        raise ConfigInheritanceError(f"config error: {path} does not hold a mapping")
    return data


def resolve(data, folder, _chain=()):
    """``data`` (a config mapping read from a file in ``folder``) with its ``extends`` chain applied."""
    data = dict(data)
    base_name = data.pop(EXTENDS, None)
    if base_name is None:
        return data
    path = os.path.normpath(os.path.join(folder, str(base_name)))
    if path in _chain:
        raise ConfigInheritanceError(f"config error: {EXTENDS}: {base_name!r} loops ({' -> '.join(_chain + (path,))})")
    if not os.path.exists(path):
        raise ConfigInheritanceError(f"config error: {EXTENDS}: {base_name!r} not found (looked for {path})")
    base = resolve(_read(path), os.path.dirname(path), _chain + (path,))
    return merge(base, data)


def load(path, defaults=True):
    """The full configuration of the file ``path``: its ``extends`` chain resolved and, unless
    ``defaults`` is false, checked against the schema with the schema's defaults filled in."""
    path = os.path.abspath(path)
    config = resolve(_read(path), os.path.dirname(path), (path,))
    return with_defaults(config) if defaults else config


def code_value(name):
    """The value the dotted ``name`` points to: a module of ``granular``, then attributes or mapping
    keys (``granular.estimators.wallfit.FIT_WINDOW``, ``granular.scenes.base.COMMON_DEFAULTS.blocks``).
    ValueError naming ``name`` if nothing is there."""
    parts = str(name).split(".")
    if parts[0] != "granular":
        raise ValueError(f"{DEFAULT_FROM}: {name!r} is not a name in granular")
    for i in range(len(parts) - 1, 0, -1):
        module = ".".join(parts[:i])
        try:
            value = importlib.import_module(module)
        except ModuleNotFoundError as e:
            if e.name is not None and (module == e.name or module.startswith(e.name + ".")):
                continue  # a shorter prefix is the module
            raise
        try:
            for attr in parts[i:]:
                value = value[attr] if isinstance(value, dict) else getattr(value, attr)
        except (KeyError, AttributeError):
            raise ValueError(f"{DEFAULT_FROM}: {name!r}: {module} has no {'.'.join(parts[i:])}") from None
        return value
    raise ValueError(f"{DEFAULT_FROM}: {name!r}: no such module")


def _schema_value(value, node):
    """A code default as the schema's node holds it: lists for tuples, decimal strings where the
    node is one (3.0 -> "3", 0.99999 -> "0.99999", the shortest string that reads back as the float)."""
    if isinstance(value, tuple):
        return [_schema_value(v, {}) for v in value]
    if node.get("$ref") == DECIMAL and not isinstance(value, str):
        text = repr(float(value))
        return text[:-2] if text.endswith(".0") else text
    return value


def _put_code_defaults(node):
    """Replace every ``default_from`` under ``node`` (in place) by the ``default`` it names."""
    if isinstance(node, dict):
        if DEFAULT_FROM in node:
            if "default" in node:
                raise ValueError(f"the schema gives both default and {DEFAULT_FROM} ({node[DEFAULT_FROM]}): one home")
            node["default"] = _schema_value(code_value(node.pop(DEFAULT_FROM)), node)
        for value in node.values():
            _put_code_defaults(value)
    elif isinstance(node, list):
        for value in node:
            _put_code_defaults(value)


@functools.lru_cache(maxsize=None)
def _schema(path):
    with open(path) as fh:
        data = yaml.safe_load(fh)
    _put_code_defaults(data)
    return data


def load_schema(path=SCHEMA):
    """The JSON schema in the YAML file ``path`` with the code's defaults put in (each
    ``default_from: NAME`` becomes ``default:`` the value of NAME); a fresh copy on every call."""
    return copy.deepcopy(_schema(os.path.abspath(path)))


def with_defaults(config, schema=SCHEMA):
    """``config`` checked against the JSON ``schema`` (a dict or the path of its YAML file), with every
    default the schema declares for a missing key filled in, in place; returns ``config``.

    The same rule as Snakemake's ``validate(config, schema)`` in the Snakefile: a ``default`` applies
    where its object is present, so a default inside an optional section (helfand, validation)
    appears only with that section. A config that breaks the schema raises
    ``jsonschema.ValidationError``.
    """
    import jsonschema

    if not isinstance(schema, dict):
        schema = load_schema(schema)
    base = jsonschema.validators.validator_for(schema)
    set_properties = base.VALIDATORS["properties"]

    def properties_with_defaults(validator, properties, instance, subschema):
        if isinstance(instance, dict):
            for key, sub in properties.items():
                if isinstance(sub, dict) and "default" in sub:
                    instance.setdefault(key, copy.deepcopy(sub["default"]))
        yield from set_properties(validator, properties, instance, subschema)

    validator = jsonschema.validators.extend(base, {"properties": properties_with_defaults})
    validator(schema).validate(config)
    return config


def resolve_in_place(config, configfiles):
    """Apply ``extends`` to Snakemake's already loaded ``config`` (keeping its --config overrides).

    The base is taken relative to the last of ``configfiles`` that names one.
    """
    if EXTENDS not in config:
        return config
    folder = os.getcwd()
    for f in reversed([str(p) for p in configfiles or []]):
        if EXTENDS in _read(f):
            folder = os.path.dirname(os.path.abspath(f))
            break
    merged = resolve(config, folder)
    config.clear()
    config.update(merged)
    return config
