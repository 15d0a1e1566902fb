"""Subcommands of the `bt` stage: `render` (BehaviorTree.CPP XML -> PNG/SVG diagram)."""

from __future__ import annotations

import argparse


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add this stage's subcommands."""
    render = subparsers.add_parser(
        "render", help="BehaviorTree.CPP XML -> PNG/SVG diagram",
        description="Draw the main tree of a BehaviorTree.CPP XML file (SubTrees expanded, "
                    "sequences as →, fallbacks as ?, conditions as ellipses, actions as "
                    "boxes). The format follows the output suffix (.png or .svg).")
    render.add_argument("tree", help="BehaviorTree.CPP XML file")
    render.add_argument("-o", "--output", required=True, help="output .png or .svg")
    render.add_argument("--main-tree", default=None, help="tree ID to draw (default: "
                        "main_tree_to_execute)")
    render.set_defaults(handler=_render)


def _render(args: argparse.Namespace) -> int:
    from tampbt.bt.render import check_loadable, render
    from tampbt.bt.xml_reader import read_file
    from tampbt.generate.nodes import declaration_factory

    doc = read_file(args.tree)
    # Draw only what BehaviorTree.CPP could load: the node catalogue plus the file's models.
    check_loadable(doc, declaration_factory(), main_tree_id=args.main_tree)
    out = render(doc, args.output, main_tree_id=args.main_tree)
    print(f"wrote {out}")
    return 0
