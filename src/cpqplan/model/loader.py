"""Read model files: YAML, ``extends`` (include a base model, then add or override), schema checks."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import yaml
from pydantic import ValidationError

from ..errors import CpqplanError, ModelError
from ..jsonfile import MIB, check_nesting, read_text, too_deep
from .compiled import CompiledModel, compile_model
from .spec import Model, Value

MERGED_BY_NAME = ("parameters", "quantities", "conditions", "scenarios")
# a model, problem or ASPQSIM file: three times tanks_1000 (0.65 MiB, the largest `cpqplan generate` makes);
# PyYAML reads about 0.2 MiB/s, so the largest file takes ~10 s
MAX_MODEL_BYTES = 2 * MIB


class _UniqueKeys(yaml.SafeLoader):
    """Safe YAML that refuses a mapping giving a key twice (plain YAML keeps the last one silently, so a
    quantity or rule written twice would vanish)."""


def _mapping(loader: _UniqueKeys, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
    loader.flatten_mapping(node)
    seen: set[Any] = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if isinstance(key, str | int | float | bool) and key in seen:
            raise yaml.constructor.ConstructorError(None, None, f"the key {key!r} is given twice",
                                                    key_node.start_mark)
        seen.add(key)
    return loader.construct_mapping(node, deep)


_UniqueKeys.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _mapping)


def read_yaml(path: Path, source: str | None = None, *, error: type[CpqplanError] = ModelError,
              what: str = "a model file must be a YAML mapping (name:, quantities:, rules:, ...)") -> dict[str, Any]:
    """The YAML mapping in ``path`` (at most MAX_MODEL_BYTES of UTF-8, nested at most MAX_NESTING deep);
    errors (``error``, a model error unless the file is something else) name the file as ``source``
    (default: the path as given), and ``what`` says what the file must hold."""
    source = source or str(path)
    text = read_text(path, MAX_MODEL_BYTES, error, source=source)
    try:
        data = yaml.load(text, Loader=_UniqueKeys)  # a SafeLoader
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else None
        reason = getattr(exc, "problem", None) or str(exc)
        raise error(f"malformed YAML: {reason}", source=source, field=where) from exc
    except RecursionError as exc:
        raise too_deep(error, source) from exc
    check_nesting(data, error, source)
    if not isinstance(data, dict):
        raise error(what, source=source)
    return data


def _merge(base: dict[str, Any], child: dict[str, Any]) -> dict[str, Any]:
    """Child fields override the base's; named collections merge by name; rules merge by rule name."""
    out = dict(base)
    for key, value in child.items():
        if key in MERGED_BY_NAME and isinstance(base.get(key), dict) and isinstance(value, dict):
            out[key] = {**base[key], **value}
        elif key in ("rules", "forbidden", "costs") and isinstance(base.get(key), list) and isinstance(value, list):
            merged = {r.get("name"): r for r in base[key] if isinstance(r, dict)}
            for r in value:
                merged[r.get("name") if isinstance(r, dict) else id(r)] = r
            out[key] = list(merged.values())
        else:
            out[key] = value
    for name in child.get("remove_rules", []) or []:
        out["rules"] = [r for r in out.get("rules", []) if r.get("name") != name]
    out.pop("remove_rules", None)
    return out


def load_raw(path: Path, source: str | None = None, _chain: tuple[Path, ...] = ()) -> dict[str, Any]:
    """The YAML mapping with every ``extends`` resolved (paths relative to the including file).

    ``source`` is how messages name the file (default: the path as given); an extended file is named
    by its path relative to that.
    """
    source = source or str(path)
    resolved = path.resolve()
    if resolved in _chain:
        raise ModelError("extends forms a cycle: " + " -> ".join(p.name for p in (*_chain, resolved)),
                         source=source)
    data = read_yaml(path, source)
    parent = data.pop("extends", None)
    if parent is None:
        return data
    if not isinstance(parent, str):
        raise ModelError("extends must be a path to a model file", source=source, field="extends")
    base_path = path.parent / parent
    if not base_path.exists():
        raise ModelError(f"the model it extends does not exist: {parent}", source=source, field="extends")
    return _merge(load_raw(base_path, str(Path(source).parent / parent), (*_chain, resolved)), data)


def validation_details(exc: ValidationError) -> list[str]:
    details = []
    for err in exc.errors():
        loc = ".".join(str(p) for p in err["loc"] if not str(p).startswith("function-"))
        msg = err["msg"].removeprefix("Value error, ")
        details.append(f"{loc or '(top level)'}: {msg}")
    return details


def spec_from_dict(data: Mapping[str, Any], source: str | None = None) -> Model:
    try:
        return Model.model_validate(dict(data))
    except ValidationError as exc:
        raise ModelError("the model does not follow the schema", source=source,
                         details=validation_details(exc)) from exc


def load_spec(path: str | Path, source: str | None = None) -> Model:
    """A model file (its ``extends`` resolved) as the unevaluated spec; errors name the file as ``source``."""
    path = Path(path)
    source = source or str(path)
    return spec_from_dict(load_raw(path, source), source=source)


def load_model(path: str | Path, overrides: Mapping[str, Value] | None = None) -> CompiledModel:
    """Load, validate and compile a model file (``overrides`` set parameter values)."""
    path = Path(path)
    spec = load_spec(path)
    return compile_model(spec, overrides, source=str(path))


def dump_yaml(spec: Model) -> str:
    """``spec`` as model YAML, which ``load_spec`` reads back to an equal spec."""
    return yaml.safe_dump(spec.model_dump(), sort_keys=False, allow_unicode=True)
