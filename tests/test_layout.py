"""The package's shape is a contract (issue #13; the standards: modules stay under 500 lines)."""

from pathlib import Path

import fahpnav

LIMIT = 500  # lines per module, from the project's standards


def test_every_module_stays_under_the_line_limit():
    root = Path(fahpnav.__file__).parent
    sizes = {str(p.relative_to(root)): len(p.read_text().splitlines())
             for p in root.rglob("*.py")}
    assert len(sizes) > 20  # the walk found the package
    assert {name: n for name, n in sizes.items() if n > LIMIT} == {}
