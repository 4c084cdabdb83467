"""``.. railmbs-help:: COMMAND``: the help text of ``railmbs COMMAND`` (or of ``railmbs`` itself with no
argument), generated from the command at build time, so the reference cannot drift from the code."""

from docutils import nodes
from sphinx.util.docutils import SphinxDirective


def help_text(command: str | None) -> str:
    from typer.testing import CliRunner

    from railmbs.cli import app

    args = ([command] if command else []) + ["--help"]
    result = CliRunner().invoke(app, args, env={"COLUMNS": "110", "NO_COLOR": "1", "TERM": "dumb"})
    if result.exit_code != 0:
        raise RuntimeError(f"railmbs {' '.join(args)} exited {result.exit_code}: {result.output}")
    return result.output.rstrip()


class RailmbsHelp(SphinxDirective):
    optional_arguments = 1

    def run(self):
        text = help_text(self.arguments[0] if self.arguments else None)
        return [nodes.literal_block(text, text)]


def setup(app):
    app.add_directive("railmbs-help", RailmbsHelp)
    return {"parallel_read_safe": True}
