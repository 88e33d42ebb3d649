"""The shape of a YAML document checked against a config schema before pydrake's loader reads it.

pydrake's `yaml_load_typed` trusts the shape of what it reads: a scalar where a mapping belongs is
an AssertionError, a quoted "5" where a number belongs is taken as 5, a plain ``abcd`` where a list
belongs is read letter by letter. `check_yaml` parses the text with PyYAML (pydrake's parser too),
walks the nodes against the type hints of the schema (dataclasses, pydrake's bound configs with
``__fields__``, ``list[...]``, ``Optional``, and the tagged ``Union`` of the estimator configs), and
raises a one-line ValueError naming the field path, the value and its line. A key given twice is
refused (YAML keeps the last); merge keys (``<<: *anchor``) and the private root keys that pydrake
ignores (``_name: &anchor ...``) are taken as pydrake takes them.
"""

from __future__ import annotations

import dataclasses
import re
import types
import typing

import yaml

# The deepest nesting of mappings and sequences accepted. A Scenario nests four deep
# (disturbance.terms[i].direction); PyYAML's composer recurses once per level and would run out of
# Python stack near a thousand.
MAX_DEPTH = 32

_STANDARD = "tag:yaml.org,2002:"
_NUMBER = re.compile(r"[-+]?(\d[\d_]*(\.\d*)?|\.\d+)([eE][-+]?\d+)?")


class _Loader(yaml.SafeLoader):
    """PyYAML's safe loader, used for its composer and its merge-key flattening only."""


def compose(text: str, where: str) -> yaml.Node | None:
    """The node tree of `text` (None for an empty document), or a one-line ValueError for a YAML
    syntax error or nesting deeper than MAX_DEPTH."""
    try:
        depth = 0
        for event in yaml.parse(text, Loader=_Loader):  # the parser keeps its own stack: no recursion
            if isinstance(event, yaml.CollectionStartEvent):
                depth += 1
                if depth > MAX_DEPTH:
                    raise ValueError(f"{where}: YAML nested deeper than {MAX_DEPTH} levels "
                                     f"(line {event.start_mark.line + 1}); a Scenario nests 4 deep")
            elif isinstance(event, yaml.CollectionEndEvent):
                depth -= 1
        loader = _Loader(text)
        try:
            return loader.get_single_node()
        finally:
            loader.dispose()
    except yaml.YAMLError as error:
        raise ValueError(f"{where}: YAML syntax: {_yaml_problem(error)}") from None


def _yaml_problem(error: yaml.YAMLError) -> str:
    mark = getattr(error, "problem_mark", None)
    at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
    problem = getattr(error, "problem", None)
    context = getattr(error, "context", None)
    # A problem of the "but found ..." form reads only after its context ("expected a single document").
    text = f"{context}, {problem}" if problem and context and problem.startswith("but") else (problem or str(error))
    return f"{' '.join(text.split())}{at}"


def check_yaml(text: str, schema: type, where: str) -> tuple[str, ...] | None:
    """Checks `text` against `schema`; returns its top-level keys, or None for an empty document.

    Raises:
        ValueError: one line, prefixed with `where`, naming the field path and the line.
    """
    node = compose(text, where)
    if node is None or (isinstance(node, yaml.ScalarNode) and node.tag == _STANDARD + "null"):
        return None
    loader = _Loader("")
    try:
        if not isinstance(node, yaml.MappingNode):
            raise _Refusal("the document", f"expected a mapping of {schema.__name__}'s fields, got "
                           f"{_describe(node)}", node)
        return tuple(_walk_fields(loader, node, schema, "", root=True))
    except _Refusal as refusal:
        raise ValueError(f"{where}: {refusal}") from None
    except yaml.YAMLError as error:  # a merge key of something other than mappings
        raise ValueError(f"{where}: YAML: {_yaml_problem(error)}") from None
    finally:
        loader.dispose()


def top_level_scalar(text: str, where: str, key: str) -> str:
    """The scalar text of `key` at the top level of a text that has passed `check_yaml` with `key`
    among its keys (merge keys flattened as the load does)."""
    loader = _Loader("")
    try:
        return dict(_items(loader, compose(text, where), ""))[key].value
    finally:
        loader.dispose()


class _Refusal(Exception):
    def __init__(self, path: str, problem: str, node: yaml.Node):
        super().__init__(_printable(f"{path or 'the document'}: {problem} (line {node.start_mark.line + 1})"))


def _printable(text: str) -> str:
    """`text` with each character that does not print (a form feed or a control character in a key
    the user gave) escaped, so that the message stays one line."""
    return "".join(c if c.isprintable() else c.encode("unicode_escape").decode("ascii") for c in text)


def _describe(node: yaml.Node) -> str:
    if isinstance(node, yaml.MappingNode):
        return "a mapping"
    if isinstance(node, yaml.SequenceNode):
        return "a list"
    text = node.value if len(node.value) <= 40 else node.value[:40] + "..."
    return text if node.style is None else f"{text!r} (a quoted string)"


def _field_types(schema: type) -> dict[str, object]:
    if dataclasses.is_dataclass(schema):
        return typing.get_type_hints(schema)
    return {item.name: item.type for item in schema.__fields__}  # pydrake's DefAttributesUsingSerialize


def _is_record(schema) -> bool:
    return isinstance(schema, type) and (dataclasses.is_dataclass(schema) or hasattr(schema, "__fields__"))


def _walk_fields(loader: _Loader, node: yaml.MappingNode, schema: type, path: str, root: bool = False) -> list[str]:
    """Walks a mapping of a record's fields; returns the keys given."""
    fields = _field_types(schema)
    keys = []
    for key, value in _items(loader, node, path):
        where = f"{path}.{key}" if path else key
        if root and key.startswith("_"):  # private: pydrake drops them (a place for anchors)
            continue
        if key not in fields:
            raise _Refusal(where, f"unknown field of {schema.__name__} (its fields: {', '.join(fields)})", value)
        _walk(loader, value, fields[key], where)
        keys.append(key)
    return keys


def _items(loader: _Loader, node: yaml.MappingNode, path: str) -> list[tuple[str, yaml.Node]]:
    """The (key, value node) pairs of a mapping, merge keys flattened as PyYAML does (the explicit
    keys win); a key given twice explicitly is refused."""
    seen = set()
    for key_node, _ in node.value:
        if key_node.tag == _STANDARD + "merge":
            continue
        if not isinstance(key_node, yaml.ScalarNode):
            raise _Refusal(path, f"a key must be a name, got {_describe(key_node)}", key_node)
        if key_node.value in seen:
            raise _Refusal(path, f"key {key_node.value!r} given twice", key_node)
        seen.add(key_node.value)
    loader.flatten_mapping(node)
    merged: dict[str, yaml.Node] = {}
    for key_node, value_node in node.value:
        if not isinstance(key_node, yaml.ScalarNode):
            raise _Refusal(path, f"a key must be a name, got {_describe(key_node)}", key_node)
        merged.pop(key_node.value, None)
        merged[key_node.value] = value_node
    return list(merged.items())


def _is_null(node: yaml.Node) -> bool:
    return isinstance(node, yaml.ScalarNode) and node.tag == _STANDARD + "null"


def _walk(loader: _Loader, node: yaml.Node, schema, path: str) -> None:
    origin, arguments = typing.get_origin(schema), typing.get_args(schema)
    if origin in (typing.Union, types.UnionType):
        choices = [choice for choice in arguments if choice is not type(None)]
        if _is_null(node) and len(choices) < len(arguments):
            return
        if len(choices) == 1:
            return _walk(loader, node, choices[0], path)
        return _walk_choice(loader, node, choices, path)
    if node.tag.startswith("!"):
        raise _Refusal(path, f"a tag ({node.tag}) where no choice of type belongs", node)
    if origin in (list, typing.List):
        if not isinstance(node, yaml.SequenceNode):
            raise _Refusal(path, f"expected a list, got {_describe(node)}", node)
        for i, item in enumerate(node.value):
            _walk(loader, item, arguments[0], f"{path}[{i}]")
        return
    if _is_record(schema):
        if not isinstance(node, yaml.MappingNode):
            raise _Refusal(path, f"expected a mapping (a {schema.__name__}), got {_describe(node)}", node)
        _walk_fields(loader, node, schema, path)
        return
    _check_scalar(node, schema, path)


def _walk_choice(loader: _Loader, node: yaml.Node, choices: list, path: str) -> None:
    """A Union of records: a mapping, its type chosen by a tag (``!AdaptiveEstimator {...}``) or,
    untagged, the first (pydrake's rule)."""
    names = {choice.__name__: choice for choice in choices}
    tags = ", ".join(f"!{name}" for name in names)
    chosen = choices[0]
    if node.tag.startswith("!"):
        chosen = names.get(node.tag[1:])
        if chosen is None:
            raise _Refusal(path, f"unknown tag {node.tag} (one of {tags})", node)
    if not isinstance(node, yaml.MappingNode):
        raise _Refusal(path, f"expected a mapping, e.g. {tags.split(', ')[-1]} {{...}}, got {_describe(node)}", node)
    _walk_fields(loader, node, chosen, path)


def _check_scalar(node: yaml.Node, schema, path: str) -> None:
    """A number, a whole number, true or false, or a string, as the schema's type says; a quoted
    string is not a number (pydrake would convert it)."""
    kinds = {float: "a number", int: "a whole number", bool: "true or false", str: "a string"}
    if schema not in kinds:
        raise _Refusal(path, f"a field of type {schema} that this check does not know", node)
    if not isinstance(node, yaml.ScalarNode):
        raise _Refusal(path, f"expected {kinds[schema]}, got {_describe(node)}", node)
    tag = node.tag[len(_STANDARD):] if node.tag.startswith(_STANDARD) else node.tag
    plain_number = node.style is None and tag == "str" and _NUMBER.fullmatch(node.value) is not None
    if schema is float:
        ok = tag in ("int", "float") or plain_number
    elif schema is int:
        ok = tag == "int" or (tag == "float" and _whole(node.value)) or (
            plain_number and re.fullmatch(r"[-+]?\d+", node.value) is not None)
    elif schema is bool:
        ok = tag == "bool"
    else:
        ok = tag == "str"
    if not ok:
        raise _Refusal(path, f"expected {kinds[schema]}, got {_describe(node)}", node)


def _whole(text: str) -> bool:
    try:
        return float(text.replace("_", "")).is_integer()
    except ValueError:
        return False
