"""The workflow config's JSON schema: loading, filling defaults, one-line error messages.

``workflow/schemas/config.schema.yaml`` declares every config section; :func:`validate`
checks a config against it (filling ``default`` values as it goes) and turns the best-matching
error into one line naming key, value and what is allowed, raised as a :class:`ConfigError`.
The model parameter and option defaults come from :mod:`dsac.params` (:func:`table_defaults`),
so do the per-cell analyses' bounds (:func:`table_bounds`, from ``SETTINGS``, which the library
and the CLI read too): the schema file's copies are documentation, kept equal by a test.
"""

from __future__ import annotations

import copy
import json
import os
import re
from collections.abc import Iterable
from typing import Any

from ..params import INF, MODEL_PARAMS, OPTION_PARAMS, SETTINGS, Count


class ConfigError(ValueError):
    """A bad workflow/sweep config: one line naming the key, the value and what is allowed."""


def load_yaml(path: str | os.PathLike) -> Any:
    """A YAML (or JSON) file, refusing a key given twice in one mapping (PyYAML, and Snakemake's
    own loader, keep the last silently): a :class:`ConfigError` naming the file, the key and
    both lines; so is a byte that is not UTF-8, or YAML that does not parse. YAML merge keys
    (``<<``) still override as YAML says."""
    import yaml

    class StrictLoader(yaml.SafeLoader):
        pass

    def construct_mapping(loader, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen: dict[Any, int] = {}
            for key_node, _value in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = loader.construct_object(key_node, deep=True)
                try:
                    first = seen.get(key)
                except TypeError:  # an unhashable key: PyYAML's own error follows
                    continue
                line = key_node.start_mark.line + 1
                if first is not None:
                    raise ConfigError(f"config error: {path} line {line}: duplicate key {key!r} "
                                      f"(also on line {first}); allowed: each key once in a "
                                      "mapping")
                seen[key] = line
        return yaml.SafeLoader.construct_mapping(loader, node, deep=deep)

    StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG,
                                 construct_mapping)
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:  # a directory, a dangling link, unreadable
        link = f" (a link to {os.readlink(path)})" if os.path.islink(path) else ""
        raise ConfigError(f"config error: {path}{link}: {e.strerror or e}; allowed: a readable "
                          "YAML file") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data[:e.start].count(b"\n") + 1
        raise ConfigError(f"config error: {path} line {line}: byte 0x{data[e.start]:02x} is not "
                          "UTF-8; allowed: a file in UTF-8") from None
    try:
        return yaml.load(text, Loader=StrictLoader)  # noqa: S506 - a SafeLoader subclass
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        where = f" line {mark.line + 1}" if mark is not None else ""
        what = " ".join(str(getattr(e, "problem", None) or e).split())
        raise ConfigError(f"config error: {path}{where}: not valid YAML ({what})") from None


_load_yaml = load_yaml


def _fill_defaults_validator(schema: dict):
    """A Draft 2020-12 validator that fills ``default`` values into objects as it validates."""
    from jsonschema import Draft202012Validator, validators

    base_props = Draft202012Validator.VALIDATORS["properties"]

    def set_defaults(validator, properties, instance, schema):
        if isinstance(instance, dict):
            for prop, sub in properties.items():
                # a null default documents "absent: inherit / not run"; it is not filled in
                if sub.get("default") is not None and prop not in instance:
                    instance[prop] = copy.deepcopy(sub["default"])
        yield from base_props(validator, properties, instance, schema)

    # an integer is an int, as the library's counts are (dsac.params.Count): JSON Schema's
    # "integer" also takes 50.0, which the library refuses
    types = Draft202012Validator.TYPE_CHECKER.redefine(
        "integer", lambda _checker, x: isinstance(x, int) and not isinstance(x, bool))
    cls = validators.extend(Draft202012Validator, {"properties": set_defaults},
                            type_checker=types)
    return cls(schema)


def given(d: dict | None) -> dict:
    """The entries of ``d`` that are not None (null means "inherit" / "not given")."""
    return {k: v for k, v in (d or {}).items() if v is not None}


def key_path(path: Iterable[Any]) -> str:
    """A key as a config reader writes it: ``sweeps.m.grid.A``, ``...blocked_depths[1]``."""
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out or "(top level)"


def short(v: Any) -> str:
    """A value for a one-line message (JSON, at most 60 characters)."""
    text = json.dumps(v, default=str) if not isinstance(v, str) else repr(v)
    return text if len(text) <= 60 else text[:57] + "..."


#: a JSON schema type as a config error names it (a node's ``x-allowed`` says more, where set)
TYPE_WORDS = {"object": "a mapping", "array": "a list", "null": "null", "integer": "an integer",
              "number": "a number", "boolean": "true/false", "string": "text"}


def _first_sentence(node: dict) -> str:
    """The first sentence of a schema node's description (what a section may hold)."""
    descr = " ".join(str(node.get("description", "")).split())
    return descr.split(". ")[0].rstrip(".") if descr else "see the schema"


def _schema_message(err) -> str:
    """One line: key, value, what is allowed."""
    key = key_path(err.absolute_path)
    v = err.validator
    val = err.validator_value
    inst = err.instance
    if v == "additionalProperties":
        allowed = sorted(err.schema.get("properties", {}))
        pat = err.schema.get("patternProperties")
        # the offending key itself: neither a declared property nor matching a pattern, in the
        # config's order (not the alphabetically first name of the section)
        extra = [k for k in inst if k not in allowed and not any(
            re.search(p, str(k)) for p in (pat or {}))] if isinstance(inst, dict) else []
        name = extra[0] if extra else "?"
        where = f"{key}.{name}" if key != "(top level)" else name
        if pat:
            return (f"config error: {where}: the name is not allowed; allowed: names matching "
                    f"{list(pat)[0]}")
        return f"config error: {where}: unknown key; allowed: {', '.join(allowed)}"
    if v == "required":
        missing = [r for r in val if r not in inst]
        return f"config error: {key}.{missing[0] if missing else '?'} is missing; it is required"
    if v == "enum":
        return f"config error: {key} = {short(inst)}; allowed: one of {', '.join(map(str, val))}"
    if v == "type":
        types = val if isinstance(val, list) else [val]
        words = [TYPE_WORDS.get(t, t) for t in types]
        listed = ", ".join(words[:-1]) + " or " + words[-1] if len(words) > 1 else words[0]
        allowed = err.schema.get("x-allowed") or listed
        return f"config error: {key} = {short(inst)}; allowed: {allowed}"
    bounds = {"minimum": ">=", "maximum": "<=", "exclusiveMinimum": ">", "exclusiveMaximum": "<"}
    if v in bounds:
        return f"config error: {key} = {short(inst)}; allowed: {bounds[v]} {val}"
    if v in ("minItems", "maxItems"):
        word = "at least" if v == "minItems" else "at most"
        return f"config error: {key} = {short(inst)}; allowed: a list of {word} {val} items"
    if v in ("minProperties", "maxProperties"):
        word = "at least" if v == "minProperties" else "at most"
        return f"config error: {key} = {short(inst)}; allowed: {word} {val} entries"
    if v == "pattern":
        return f"config error: {key} = {short(inst)}; allowed: text matching {val}"
    if v in ("oneOf", "anyOf"):
        return f"config error: {key} = {short(inst)}; allowed: {_first_sentence(err.schema)}"
    msg = err.message.splitlines()[0]
    return f"config error: {key} = {short(inst)}; {msg}"


def table_defaults(schema: dict) -> dict:
    """Set the schema's model parameter and option defaults from :mod:`dsac.params` (in place).

    The parameter table is the one declaration; the defaults written in the schema file are
    documentation, kept equal to the table by a test.
    """
    model = schema.get("properties", {}).get("model", {}).get("properties", {})
    for section, table in (("params", MODEL_PARAMS), ("options", OPTION_PARAMS)):
        props = model.get(section, {}).get("properties", {})
        for name, spec in table.items():
            if name in props and spec.default is not None:
                props[name]["default"] = spec.default
    return schema


def setting_bounds(spec) -> dict[str, Any]:
    """The JSON-schema bounds of one :data:`dsac.params.SETTINGS` entry."""
    if isinstance(spec, Count):
        return {"minimum": spec.lo, "maximum": spec.hi}
    out: dict[str, Any] = {("exclusiveMinimum" if spec.lo_open else "minimum"): spec.lo}
    if spec.hi != INF:
        out["exclusiveMaximum" if spec.hi_open else "maximum"] = spec.hi
    return out


#: where a section of :data:`dsac.params.SETTINGS` sits in the schema (the per-cell analyses
#: at ``$defs.<section>``)
SECTION_PATHS = {"basin": ("properties", "reproduction", "properties", "basin")}


def section_properties(schema: dict, section: str) -> dict:
    """The ``properties`` of the schema's entry for a :data:`dsac.params.SETTINGS` section
    (empty when the config has no such section)."""
    node = schema
    for key in SECTION_PATHS.get(section, ("$defs", section)):
        node = node.get(key, {})
    return node.get("properties", {})


def table_bounds(schema: dict) -> dict:
    """Set the bounds of every setting of the config that :data:`dsac.params.SETTINGS`
    declares (``$defs.<analysis>.<setting>``, the basin's) from it (in place): the library's
    own ranges."""
    for section, table in SETTINGS.items():
        props = section_properties(schema, section)
        for name, spec in table.items():
            if name in props:
                for key in ("minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum"):
                    props[name].pop(key, None)
                props[name].update(setting_bounds(spec))
    return schema


def validate(config: dict, schema: str | os.PathLike | dict) -> None:
    """Validate ``config`` against ``schema`` (a path to YAML/JSON, or the loaded dict) in
    place, defaults filled; the first problem is a one-line :class:`ConfigError`."""
    from jsonschema.exceptions import best_match

    sch = _load_yaml(schema) if not isinstance(schema, dict) else copy.deepcopy(schema)
    table_defaults(sch)
    table_bounds(sch)
    if not isinstance(config, dict):
        raise ConfigError(f"config error: the config is {type(config).__name__}; "
                          "allowed: a mapping")
    validator = _fill_defaults_validator(sch)
    err = best_match(validator.iter_errors(config))
    if err is not None:
        raise ConfigError(_schema_message(err))
