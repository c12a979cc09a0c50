"""Checks of a scenario's raw YAML before ``yaml_load_typed`` loads it, so that a
bad value names its field: a key given twice, a value not of its field's type,
and the one-line text of a parser's error."""

import dataclasses
import types
import typing

import numpy as np
import yaml
from pydrake.common import pretty_class_name

__all__ = ["check_unique_keys", "check_yaml_types", "yaml_error_text"]


def yaml_error_text(where, error):
    """One line for a YAML parser's (multi-line) error: where, the line, what."""
    mark = getattr(error, "problem_mark", None)
    problem = getattr(error, "problem", None) or str(error).splitlines()[0]
    line = f" line {mark.line + 1}:" if mark is not None else ""
    return f"{where}:{line} {problem}"


def check_unique_keys(text):
    """Raises ValueError("line L: key.path: given twice …") for a key given twice
    in one mapping of the YAML ``text`` (PyYAML would keep the last one silently).
    Works on the composed nodes, so that any tag (``!IbvsPoints``) passes."""
    done = set()

    def walk(node, path):
        if id(node) in done:  # An alias of a node already walked.
            return
        done.add(id(node))
        if isinstance(node, yaml.SequenceNode):
            for i, item in enumerate(node.value):
                walk(item, f"{path}[{i}]")
        elif isinstance(node, yaml.MappingNode):
            lines = {}
            for key, value in node.value:
                if not isinstance(key, yaml.ScalarNode) or key.tag.endswith(":merge"):
                    walk(value, path)
                    continue
                name = f"{path}.{key.value}" if path else key.value
                line = key.start_mark.line + 1
                if key.value in lines:
                    raise ValueError(f"line {line}: {name}: given twice (first on line "
                                     f"{lines[key.value]}); give each key once")
                lines[key.value] = line
                walk(value, name)

    walk(yaml.compose(text, Loader=yaml.SafeLoader), "")


_SCALARS = {float: "a number", int: "an integer", str: "a string", bool: "true or false"}


def check_yaml_types(value, schema, path=""):
    """Raises ValueError("path: expected …, got …") where the raw YAML ``value``
    (what yaml_load_data gives: dicts, lists, scalars; a tagged mapping has a
    "_tag" key) does not fit ``schema``, the type yaml_load_typed loads it into:
    float, int, str, bool, list[…], a numpy array (a list of numbers), a dataclass
    or a Drake schema class (a mapping of its fields), or a Union (a mapping picked
    by its tag, else the first option). An int field takes only an integer: not
    1000.0, not 1.0e3 (which PyYAML reads as a string). A float field also takes a
    string that is a number (PyYAML reads 1e-3 so; yaml_load_typed converts it)."""
    origin, args = typing.get_origin(schema), typing.get_args(schema)
    if schema in _SCALARS:
        if not _is_scalar(value, schema):
            raise ValueError(f"{path}: expected {_SCALARS[schema]}, got {value!r}")
    elif origin is list or schema is np.ndarray:
        if not isinstance(value, list):
            raise ValueError(f"{path}: expected a list, got {value!r}")
        for i, item in enumerate(value):
            check_yaml_types(item, args[0] if args else float, f"{path}[{i}]")
    elif origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return
        options = [a for a in args if a is not type(None)
                   and not pretty_class_name(a).startswith("_")]
        tags = {"!" + pretty_class_name(a).split("[")[0]: a for a in options
                if _fields(a) is not None}
        if isinstance(value, dict) and "_tag" in value:
            tag = value["_tag"]
            if tag not in tags:
                raise ValueError(f"{path}: unknown tag {tag}; expected one of "
                                 f"{', '.join(tags)}")
            _check_fields({k: v for k, v in value.items() if k != "_tag"}, tags[tag],
                          path, tag)
        elif isinstance(value, dict) or _fields(options[0]) is None:
            check_yaml_types(value, options[0], path)  # Untagged: the first option.
        else:
            raise ValueError(f"{path}: expected a tagged mapping ({', '.join(tags)}), "
                             f"got {value!r}")
    else:
        _check_fields(value, schema, path, pretty_class_name(schema))


def _is_scalar(value, schema):
    if schema is float and type(value) is str:
        try:
            float(value)
        except ValueError:
            return False
        return True
    if schema is float:
        return type(value) in (int, float)
    return type(value) is schema  # A bool is no int; 1000.0 is no int.


def _fields(schema):
    """{name: type} of a dataclass or a Drake schema class; None for others."""
    if dataclasses.is_dataclass(schema):
        return {f.name: f.type for f in dataclasses.fields(schema)}
    fields = getattr(schema, "__fields__", None)
    return None if fields is None else {f.name: f.type for f in fields}


def _check_fields(value, schema, path, label):
    if not isinstance(value, dict):
        raise ValueError(f"{path or label}: expected a mapping of {label}'s fields, "
                         f"got {value!r}")
    if "_tag" in value:
        raise ValueError(f"{path or label}: takes no tag, got {value['_tag']}")
    fields = _fields(schema)
    # A Drake schema class's binding knows the size of its vectors (Transform's
    # translation: 3): try each on a default instance.
    bound = None if dataclasses.is_dataclass(schema) else schema()
    for key, item in value.items():
        name = f"{path}.{key}" if path else str(key)
        if key not in fields:
            raise ValueError(f"{name}: {label} has no field {key!r} (its fields: "
                             f"{', '.join(fields) or 'none'})")
        check_yaml_types(item, fields[key], name)
        if bound is not None and isinstance(item, list):
            try:
                setattr(bound, key, np.asarray(item, dtype=float))
            except TypeError:
                raise ValueError(f"{name}: expected {np.size(getattr(bound, key))} "
                                 f"numbers, got {len(item)}") from None
