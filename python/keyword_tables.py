#!/usr/bin/env python3
"""The keyword tables of docs/python.md, from the CLI's own option definitions (raylab.render_options(),
raylab.rte_options()).

    PYTHONPATH=build/python /usr/bin/python3 python/keyword_tables.py            # print them
    PYTHONPATH=build/python /usr/bin/python3 python/keyword_tables.py --write    # rewrite docs/python.md

--write replaces what lies between the <!-- keywords:render --> / <!-- keywords:rte --> markers and
<!-- end -->.
"""
import pathlib
import re
import sys

import raylab

DOC = pathlib.Path(__file__).resolve().parents[1] / "docs" / "python.md"


def table(rows):
    cell = lambda s: s.replace("|", "\\|")
    lines = ["| keyword | CLI option | domain | what |", "|---|---|---|---|"]
    lines += [f"| `{o['keyword']}` | `{o['option']}` | {cell(o['domain'])} | {cell(o['help'])} |" for o in rows]
    return "\n".join(lines)


TABLES = {"render": table(raylab.render_options()), "rte": table(raylab.rte_options())}

if "--write" in sys.argv:
    text = DOC.read_text()
    for name, t in TABLES.items():
        text, n = re.subn(rf"(<!-- keywords:{name} -->\n).*?(<!-- end -->)", lambda m: m[1] + t + "\n" + m[2], text,
                          flags=re.S)
        assert n == 1, f"no <!-- keywords:{name} --> ... <!-- end --> in {DOC}"
    DOC.write_text(text)
else:
    for name, t in TABLES.items():
        print(f"{name}:\n{t}\n")
