"""YAML in and out for scene files: a safe loader (no duplicate keys) and a
dumper in the style of the built-in files."""

from __future__ import annotations

import re
from typing import Any

import yaml

try:
    from yaml.cyaml import CParser as _CParser
except ImportError:  # PyYAML built without libyaml
    _CParser = None

from sarpath.scenario.errors import SceneError

#: refused before anything is built: a file larger than this, a document
#: nested deeper, one of more nodes (counted on the parser's events before
#: any is built: a box takes 13, so about 75,000 boxes, which PyYAML builds
#: in some 13 s; a larger map belongs in an OctoMap file), or one whose
#: aliases expand to more (a few KB of aliases can stand for billions)
MAX_FILE_BYTES = 16 * 1024 * 1024
MAX_DEPTH = 64
MAX_NODES = 1_000_000
MAX_EXPANDED_NODES = 5_000_000
_NODE_EVENTS = (yaml.ScalarEvent, yaml.MappingStartEvent, yaml.SequenceStartEvent, yaml.AliasEvent)


class _Resolver(yaml.resolver.BaseResolver):
    """YAML 1.2 core schema: `1e9` is a number, `yes`/`on` are text, `010`
    is ten (YAML 1.1, PyYAML's default, says otherwise on all three)."""


for _tag, _pattern, _first in (
    ("bool", r"^(?:true|True|TRUE|false|False|FALSE)$", "tTfF"),
    ("int", r"^(?:[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+)$", "-+0123456789"),
    ("float", r"^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?"
              r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$", "-+0123456789."),
    ("null", r"^(?:~|null|Null|NULL|)$", ["~", "n", "N", ""]),
):
    _Resolver.add_implicit_resolver(f"tag:yaml.org,2002:{_tag}", re.compile(_pattern), list(_first))


class _Constructor(yaml.constructor.SafeConstructor):
    """Numbers as YAML 1.2 reads them; duplicate keys refused instead of the
    last one silently kept."""

    def construct_yaml_int(self, node):
        text = self.construct_scalar(node)
        sign = -1 if text.startswith("-") else 1
        digits = text.lstrip("+-")
        if digits.startswith("0o"):
            return sign * int(digits[2:], 8)
        if digits.startswith("0x"):
            return sign * int(digits[2:], 16)
        return sign * int(digits)

    def construct_yaml_float(self, node):
        text = self.construct_scalar(node).lower()
        if text.endswith(".nan"):
            return float("nan")
        if text.endswith(".inf"):
            return float("-inf") if text.startswith("-") else float("inf")
        return float(text)

    def construct_unique_mapping(self, node, deep: bool = False) -> dict:
        seen: set[Any] = set()
        for key_node, _ in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                continue
            key = self.construct_object(key_node, deep=True)
            try:
                dup = key in seen
            except TypeError:
                continue  # unhashable key: the normal constructor complains
            if dup:
                raise yaml.constructor.ConstructorError(
                    "while constructing a mapping", node.start_mark, f"found duplicate key {key!r}",
                    key_node.start_mark)
            seen.add(key)
        return self.construct_mapping(node, deep=deep)


_Constructor.add_constructor("tag:yaml.org,2002:int", _Constructor.construct_yaml_int)
_Constructor.add_constructor("tag:yaml.org,2002:float", _Constructor.construct_yaml_float)
_Constructor.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _Constructor.construct_unique_mapping)


class _PyLoader(yaml.reader.Reader, yaml.scanner.Scanner, yaml.parser.Parser, yaml.composer.Composer,
                _Constructor, _Resolver):
    def __init__(self, stream):
        yaml.reader.Reader.__init__(self, stream)
        yaml.scanner.Scanner.__init__(self)
        yaml.parser.Parser.__init__(self)
        yaml.composer.Composer.__init__(self)
        _Constructor.__init__(self)
        _Resolver.__init__(self)


if _CParser is not None:
    class _CLoader(_CParser, _Constructor, _Resolver):
        """libyaml's parser (some 20 times faster on large files) with the
        same constructor and resolver."""

        def __init__(self, stream):
            _CParser.__init__(self, stream)
            _Constructor.__init__(self)
            _Resolver.__init__(self)

    _Loader: type = _CLoader
else:
    _Loader = _PyLoader


def _check_shape(root: yaml.Node) -> str | None:
    """Why the document is too deep or expands too far, or None. Aliases
    are the same node object as their anchor, so sizes are memoised per
    node and a node met again on its own branch is a cycle."""
    size: dict[int, int] = {}
    # (node, the keys leading to it, children pushed yet)
    stack: list[tuple[yaml.Node, tuple[str, ...], bool]] = [(root, (), False)]
    on_branch: set[int] = set()
    while stack:
        node, path, expanded = stack.pop()
        key = id(node)
        if len(path) >= MAX_DEPTH:
            return f"{_dotted(path[:8])}...: it is nested more than {MAX_DEPTH} levels deep (line {node.start_mark.line + 1})"
        if isinstance(node, yaml.MappingNode):
            children = [(c, path + (k.value if isinstance(k, yaml.ScalarNode) else "?",))
                        for k, v in node.value for c in (k, v)]
        elif isinstance(node, yaml.SequenceNode):
            children = [(c, path + (f"[{i}]",)) for i, c in enumerate(node.value)]
        else:
            children = []
        if not expanded:
            if key in size:
                continue
            if key in on_branch:
                return f"{_dotted(path)}: an alias refers to a node that contains it (a recursive structure)"
            on_branch.add(key)
            stack.append((node, path, True))
            stack.extend((c, p, False) for c, p in children if id(c) not in size)
            continue
        on_branch.discard(key)
        size[key] = 1 + sum(size.get(id(c), 0) for c, _ in children)
        if size[key] > MAX_EXPANDED_NODES:
            return f"its aliases expand to more than {MAX_EXPANDED_NODES:,} nodes"
    return None


def _dotted(path: tuple[str, ...]) -> str:
    """`obstacles[2].center`, as the scene's errors name fields (a list at
    the top: `the top level[0][1]`)."""
    dotted = "".join(p if p.startswith("[") or i == 0 else f".{p}" for i, p in enumerate(path))
    return "the top level" + dotted if not path or path[0].startswith("[") else dotted


def load_yaml(text: str, label: str) -> Any:
    """The data of a YAML document, or :class:`SceneError` naming the line
    and the problem. Refuses documents that are too large, too deeply nested
    or that expand through aliases beyond the limits above."""
    if len(text) > MAX_FILE_BYTES:
        raise SceneError(f"the file is {len(text):,} characters long, over the limit of {MAX_FILE_BYTES:,}",
                         file=label)
    loader = None
    try:
        nodes = _count_nodes(text)
        if nodes > MAX_NODES:
            raise SceneError(f"refused: it holds more than {MAX_NODES:,} YAML nodes (a box obstacle takes 13; a "
                             "map this large belongs in an OctoMap .bt file)", file=label)
        loader = _Loader(text)
        node = loader.get_single_node()
        if node is None:
            return None
        problem = _check_shape(node)
        if problem is not None:
            raise SceneError(f"refused: {problem}", file=label)
        return loader.construct_document(node)
    except SceneError:
        raise
    except yaml.YAMLError as e:
        raise _yaml_error(e, label) from None
    except RecursionError:
        raise SceneError(f"refused: it is nested more than {MAX_DEPTH} levels deep", file=label) from None
    except ValueError as e:  # e.g. an integer of more digits than Python converts
        raise SceneError(f"invalid YAML value: {e}", file=label) from None
    finally:
        if loader is not None:
            loader.dispose()


def _count_nodes(text: str) -> int:
    """The document's nodes as the parser meets them, up to one past the
    limit: cheap next to building them."""
    loader = _Loader(text)
    try:
        n = 0
        while loader.check_event():
            n += isinstance(loader.get_event(), _NODE_EVENTS)
            if n > MAX_NODES:
                break
        return n
    finally:
        loader.dispose()


def _yaml_error(e: yaml.YAMLError, label: str) -> SceneError:
    mark = getattr(e, "problem_mark", None) or getattr(e, "context_mark", None)
    problem = getattr(e, "problem", None) or str(e)
    context = getattr(e, "context", None)
    text = f"invalid YAML: {problem}"
    if context:
        text += f" ({context})"
    if mark is not None:
        text = f"line {mark.line + 1}, column {mark.column + 1}: {text}"
    return SceneError(text, file=label)


class _FlowList(list):
    pass


class _FlowDict(dict):
    pass


class _Dumper(yaml.SafeDumper):
    pass


_Dumper.add_representer(_FlowList, lambda d, v: d.represent_sequence("tag:yaml.org,2002:seq", v, flow_style=True))
_Dumper.add_representer(_FlowDict, lambda d, v: d.represent_mapping("tag:yaml.org,2002:map", v, flow_style=True))


def _is_scalar(v: Any) -> bool:
    return v is None or isinstance(v, (str, bool, int, float))


def _flowify(v: Any) -> Any:
    """Short lists and 'leaf' mappings in flow style, the rest in block style."""
    if isinstance(v, (list, tuple)):
        if all(_is_scalar(x) for x in v):
            return _FlowList(v)
        return [_flowify(x) for x in v]
    if isinstance(v, dict):
        items = {k: _flowify(x) for k, x in v.items()}
        if items and all(_is_scalar(x) or isinstance(x, _FlowList) for x in items.values()):
            return _FlowDict(items)
        return items
    return v


def dump_yaml(data: dict[str, Any]) -> str:
    """YAML text for a plain-data scene, in the style of the built-in files."""
    return yaml.dump(_flowify(data), Dumper=_Dumper, sort_keys=False, width=200, allow_unicode=True)
