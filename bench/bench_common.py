"""What the experiment scripts in bench/ share: the repository root, running a
tool (stop with its stderr on failure), the tool and library arguments, and
finding the tools and the default library (built on first use)."""
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run(cmd):
    """Run cmd; return its stdout, or exit with its stderr when it fails."""
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        sys.exit("failed (%d): %s\n%s" % (r.returncode, " ".join(cmd), r.stderr))
    return r.stdout


def add_tool_arguments(ap):
    """--build (the CMake build folder) and --library (the default library, built when missing)."""
    ap.add_argument("--build", default=os.path.join(ROOT, "build"), help="CMake build folder (tools in BUILD/tools)")
    ap.add_argument("--library", default=os.path.join(ROOT, "out", "quickstart", "default.silo"))


def tools_and_library(args, needed):
    """The tools folder (each of `needed` checked) and the library's --inspect figures."""
    tools = os.path.join(args.build, "tools")
    for t in list(needed) + ["silo-pack"]:
        if not os.path.exists(os.path.join(tools, t)):
            sys.exit("%s not found in %s: build first (cmake --build %s --target %s)" % (t, tools, args.build, t))
    if not os.path.exists(args.library):
        os.makedirs(os.path.dirname(os.path.abspath(args.library)), exist_ok=True)
        print("building the default library %s" % args.library, file=sys.stderr)
        run([os.path.join(tools, "silo-pack"), os.path.join(ROOT, "data", "mocap"), "-o", args.library, "--quiet"])
    return tools, json.loads(run([os.path.join(tools, "silo-pack"), "--inspect", args.library]))
