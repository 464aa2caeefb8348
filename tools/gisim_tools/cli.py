"""The command line of a gisim tool: gisim's exit statuses (README.md), an argparse parser whose
usage errors exit 64 and whose every option must carry help, and the checks that end a tool with a
message instead of a traceback."""
import argparse
import importlib
import os
import sys

EXIT_DONE, EXIT_FAILED, EXIT_BAD_INPUT, EXIT_USAGE = 0, 1, 2, 64

# module -> (Debian package, pip requirement); tools/requirements.txt lists the same.
PACKAGES = {"numpy": ("python3-numpy", "numpy"), "matplotlib": ("python3-matplotlib", "matplotlib"),
            "scipy": ("python3-scipy", "scipy")}


def tool_name():
    return os.path.basename(sys.argv[0]) or "gisim tool"


def fail(message, status=EXIT_BAD_INPUT):
    """Ends the tool: `TOOL: error: MESSAGE` on stderr, exit 2 (bad input) unless told otherwise."""
    print(f"{tool_name()}: error: {message}", file=sys.stderr)
    sys.exit(status)


def require(*modules):
    """Imports each module, or ends the tool (exit 2) naming this interpreter and what to install.
    Call it before importing them: a tool run by an interpreter without them must not end in a traceback."""
    missing = []
    for name in modules:
        try:
            importlib.import_module(name)
        except ImportError as e:
            missing.append((name, e))
    if not missing:
        return
    names = ", ".join(name for name, _ in missing)
    debian = " ".join(PACKAGES.get(name, (f"python3-{name}",))[0] for name, _ in missing)
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    lines = [f"{tool_name()}: error: needs the Python module(s) {names}, which {sys.executable} cannot import"]
    lines += [f"  {name}: {e}" for name, e in missing]
    system = "" if sys.executable == "/usr/bin/python3" else f"; then run the tool with it: /usr/bin/python3 {sys.argv[0]}"
    lines += [f"  Debian: apt-get install {debian} (for /usr/bin/python3{system})",
              f"  pip, for this interpreter: {sys.executable} -m pip install -r {os.path.join(here, 'requirements.txt')}"]
    print("\n".join(lines), file=sys.stderr)
    sys.exit(EXIT_BAD_INPUT)


def existing_file(path, what):
    """`path`, or the tool ends (exit 2) naming `what` (an option or argument) and the path."""
    if not os.path.isfile(path):
        fail(f"{what} {path}: no such file")
    return path


def existing_dir(path, what):
    if not os.path.isdir(path):
        fail(f"{what} {path}: no such folder")
    return path


def output_apart_from_inputs(output, inputs, what):
    """Ends the tool (exit 2) when `output` is one of the files it reads, through links and `..`,
    so no tool writes over its inputs."""
    if os.path.exists(output):
        for path in inputs:
            if os.path.exists(path) and os.path.samefile(output, path):
                fail(f"{what} {output} is {path}, one of the files it reads: name another file")


class ToolParser(argparse.ArgumentParser):
    """argparse as gisim parses: a usage error (unknown option, missing argument, a value outside its
    choices or of the wrong type) exits 64, not argparse's 2, which gisim's tools keep for bad input.
    Every option and argument must say what it is: a parser with one without help refuses to run."""

    def __init__(self, **kwargs):
        kwargs.setdefault("formatter_class", argparse.RawDescriptionHelpFormatter)
        super().__init__(**kwargs)

    def error(self, message):
        self.print_usage(sys.stderr)
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} ({self.prog} --help)\n")

    def parse_known_args(self, args=None, namespace=None):
        undocumented = [a.option_strings[0] if a.option_strings else a.dest
                        for a in self._actions if not a.help and not isinstance(a, argparse._HelpAction)]
        if undocumented:
            raise TypeError(f"{self.prog}: option(s) without help text: {', '.join(undocumented)}")
        return super().parse_known_args(args, namespace)


def parser(doc, **kwargs):
    """A ToolParser whose description is the tool's docstring, whole (its usage line included)."""
    return ToolParser(description=doc, **kwargs)


def name_list(allowed, noun):
    """An argparse type: comma-separated names, each one of `allowed` (a usage error names them)."""
    def parse(text):
        names = [n for n in text.split(",") if n]
        if not names or any(n not in allowed for n in names):
            raise argparse.ArgumentTypeError(f"'{text}': allowed {noun} are {', '.join(allowed)} (comma-separated)")
        return names
    return parse
