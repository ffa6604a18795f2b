"""Every argument of every ``fuzzynav`` command has a help text, which gives its default.

The test walks the argparse tree built by :func:`fuzzynav.cli.build_parser`.
"""

from __future__ import annotations

import argparse

import pytest

from fuzzynav.cli import build_parser, main


def _parsers() -> list[tuple[str, argparse.ArgumentParser]]:
    """``(command path, parser)`` of the root parser and of every sub-command, recursively."""
    out = []
    todo = [("fuzzynav", build_parser())]
    while todo:
        name, parser = todo.pop()
        out.append((name, parser))
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                todo += [(f"{name} {cmd}", sub) for cmd, sub in action.choices.items()]
    return sorted(out, key=lambda item: item[0])


PARSERS = _parsers()
ACTIONS = [
    pytest.param(parser, action, id=f"{name}:{'/'.join(action.option_strings) or action.dest}")
    for name, parser in PARSERS
    for action in parser._actions
]


def _expanded_help(parser: argparse.ArgumentParser, action: argparse.Action) -> str:
    return parser._get_formatter()._expand_help(action)


def test_the_tree_holds_every_command():
    names = {name for name, _ in PARSERS}
    assert {"fuzzynav run", "fuzzynav bench", "fuzzynav report"} <= names
    assert {"fuzzynav scenarios generate", "fuzzynav controllers", "fuzzynav animate"} <= names


@pytest.mark.parametrize(("parser", "action"), ACTIONS)
def test_every_argument_has_help(parser, action):
    assert action.help and action.help is not argparse.SUPPRESS
    assert _expanded_help(parser, action).strip()


@pytest.mark.parametrize(("parser", "action"), ACTIONS)
def test_every_default_is_given(parser, action):
    if action.nargs == 0 or action.default in (None, argparse.SUPPRESS):
        return  # flags (store_true, --help, --version) and options without a default
    text = _expanded_help(parser, action)
    assert "default" in text and str(action.default) in text, text


@pytest.mark.parametrize(("name", "parser"), PARSERS, ids=[n for n, _ in PARSERS])
def test_every_sub_command_has_help(name, parser):
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            described = {a.dest for a in action._choices_actions if a.help}
            assert described == set(action.choices), name


@pytest.mark.parametrize("name", [n for n, _ in PARSERS])
def test_help_prints(name, capsys):
    with pytest.raises(SystemExit) as exit_:
        main([*name.split()[1:], "--help"])
    assert exit_.value.code == 0
    assert "usage: " + name in capsys.readouterr().out
