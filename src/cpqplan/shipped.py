"""Where the shipped models are: inside the installed package, or ``models/`` of a source checkout."""

from __future__ import annotations

from pathlib import Path

from .errors import ProblemError

# the Negotiator models that know the centre of mass: the statics-aware one and its face-climb sibling
STATICS_MODELS = ("negotiator_statics", "negotiator_face")
_PACKAGED = Path(__file__).parent / "shipped_models"
_CHECKOUT = Path(__file__).resolve().parents[2] / "models"


def models_dir() -> Path:
    return _PACKAGED if _PACKAGED.is_dir() else _CHECKOUT


def shipped_models() -> dict[str, Path]:
    """Shipped model files by name (the file stem)."""
    return {p.stem: p for p in sorted(models_dir().glob("*.yaml"))}


def shipped_model(name: str) -> Path:
    """The path of a shipped model by name; a ProblemError (exit 4) lists the known names."""
    models = shipped_models()
    if not isinstance(name, str) or name not in models:
        raise ProblemError(f"no shipped model {name!r} (shipped: {', '.join(models)})", field="MODEL")
    return models[name]


def negotiator_model(model: str | Path | None = None) -> Path:
    """``model`` (a variant of the Negotiator model) as a path; None is the shipped kinematic model."""
    return Path(model) if model is not None else shipped_model("negotiator_step")


def resolve_model(ref: str) -> tuple[Path, str]:
    """A model argument (a file path, or a shipped model's name) as (path, name for messages); an unknown
    name is a ProblemError (exit 4) naming the shipped models."""
    path = Path(ref)
    if path.suffix in (".yaml", ".yml") or path.exists():
        return path, ref
    return shipped_model(ref), f"{ref} (shipped model)"
