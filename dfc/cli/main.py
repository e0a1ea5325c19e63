"""The ``dfc`` command line. Each command group lives in its own module and registers itself here."""

from __future__ import annotations

import importlib

import typer
from typer.core import TyperOption

import dfc


def _flag_type(self: TyperOption, ctx) -> "str | None":
    """A flag takes no value, so ``--help`` shows no type for it (typer would show ``<bool>``)."""
    return None if self.is_flag else _option_type(self, ctx)


_option_type, TyperOption.display_type_rich = TyperOption.display_type_rich, _flag_type

app = typer.Typer(
    name="dfc",
    help="dfc: Dynamic Field Theory architectures as text. Validate, compile, run, draw and import them.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    context_settings={"help_option_names": ["-h", "--help"]},
)

_GROUPS = ("language", "compile", "run", "viz", "import_cedar", "import_cosivina", "export_cosivina", "sweep", "report", "live")


def _version(value: bool) -> None:
    if value:
        print(f"dfc {dfc.__version__}")
        raise typer.Exit()


@app.callback()
def _main(version: bool = typer.Option(False, "--version", callback=_version, is_eager=True, help="print the version and exit")) -> None:
    """dfc: Dynamic Field Theory architectures as text."""


for _group in _GROUPS:
    try:
        module = importlib.import_module(f"dfc.cli.{_group}")
    except ModuleNotFoundError as exc:  # a group not written yet
        if exc.name != f"dfc.cli.{_group}":
            raise
        continue
    module.register(app)


if __name__ == "__main__":
    app()
