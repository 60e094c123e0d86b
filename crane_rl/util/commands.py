"""Registering a ``crane-rl`` subcommand: every command's ``--help`` is its module's docstring."""

from __future__ import annotations

import argparse


def add_command(subparsers, name: str, *, help: str, doc: str, full_doc: bool = False) -> argparse.ArgumentParser:
    """A subcommand parser whose description is ``doc``: its first paragraph, or all of it verbatim.

    :param subparsers: the object ``parser.add_subparsers()`` returned
    :param name: the command (``crane-rl <name>``)
    :param help: the one-line summary ``crane-rl --help`` lists
    :param doc: the module docstring of the command
    :param full_doc: show the whole docstring with its layout (for commands with long usage notes)
    """
    if full_doc:
        return subparsers.add_parser(
            name, help=help, description=doc, formatter_class=argparse.RawDescriptionHelpFormatter
        )
    return subparsers.add_parser(name, help=help, description=doc.split("\n\n")[0])
