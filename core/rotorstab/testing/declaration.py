"""Checks of a plugin's declaration: class, role, name, version, options schema."""

from __future__ import annotations

import jsonschema

from rotorstab.roles import ROLES, Plugin

from ._base import Check, named, run_checks, who


def _is_plugin(cls: type) -> None:
    assert isinstance(cls, type) and issubclass(cls, Plugin), f"{cls!r} is not a rotorstab Plugin subclass"


def _role(cls: type[Plugin]) -> None:
    assert getattr(cls, "role", None) in ROLES, f"{who(cls)}: role must be one of {list(ROLES)}"


def _name(cls: type[Plugin]) -> None:
    assert isinstance(getattr(cls, "name", None), str) and cls.name, f"{who(cls)}: declares no name"


def _version(cls: type[Plugin]) -> None:
    assert isinstance(cls.version, str) and cls.version, f"{who(cls)}: declares no version"


def _schema(cls: type[Plugin]) -> None:
    schema = cls.options_schema
    jsonschema.Draft202012Validator.check_schema(schema)
    assert schema.get("type") == "object", f"{who(cls)}: options_schema must describe an object"


def _defaults_construct(cls: type[Plugin]) -> None:
    defaults = cls.defaults()
    jsonschema.validate(defaults, cls.options_schema)
    cls(**defaults)


def _direct_construction(cls: type[Plugin]) -> None:
    # built with no options (as a test builds it), a plugin has what the engine would give it
    options = cls().options
    defaults = cls.defaults()
    missing = sorted(set(defaults) - set(options))
    assert not missing, f"{who(cls)}: built without options, its options lack the schema defaults {missing}"


def declaration_checks(cls: type[Plugin]) -> list[tuple[str, Check]]:
    """``(name, check)`` of each declaration rule of ``cls``."""
    return named("declaration", {
        "is_a_plugin": lambda: _is_plugin(cls),
        "role": lambda: _role(cls),
        "name": lambda: _name(cls),
        "version": lambda: _version(cls),
        "options_schema": lambda: _schema(cls),
        "defaults_construct": lambda: _defaults_construct(cls),
        "direct_construction_has_defaults": lambda: _direct_construction(cls),
    })


def check_plugin_declaration(cls: type[Plugin]) -> None:
    """Name, role, version and a valid options schema whose defaults construct the plugin."""
    # the class test first: every other rule reads the class's attributes
    _is_plugin(cls)
    run_checks(declaration_checks(cls))
