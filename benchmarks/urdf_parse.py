"""What reading a large URDF costs: Pinocchio's parser beside fjmanip's checking pass.

Each file is the bundled paper arm padded to a given size, in two shapes: one long
comment (a single token, where a parse in fixed-size reads is quadratic) and many
``<visual>`` boxes in one link (many elements, where the cost is per element). Columns: Pinocchio's
``buildModelFromUrdf``, fjmanip's own pass over the file (``scan_urdf``: XML, inertials,
mimic joints), the same pass done the naive way (``ElementTree.iterparse``, skipped on
comment files above 16 MB, where it takes minutes), and ``fjmanip.load_robot`` whole.
"""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Any
from xml.etree import ElementTree

import pinocchio as pin

import fjmanip
from fjmanip.robot import urdf_file
from fjmanip.robot.resources import bundled_urdf_path

from .common import stats, table, time_call

SIZES_MB = (4, 16, 64)
_NAIVE_LIMIT_MB = 16


def _padded(path: Path, shape: str, mb: int) -> Path:
    base = bundled_urdf_path("paper_two_link").read_text()
    cut = base.find("</link>")
    size = mb * 2**20
    if shape == "comment":
        pad = "<!-- " + "x" * size + " -->"
    else:
        one = "<visual><geometry><box size='1 1 1'/></geometry></visual>"
        pad = one * (size // len(one))
    path.write_text(base[:cut] + pad + base[cut:])
    return path


def _naive(path: Path) -> None:
    for _, el in ElementTree.iterparse(path, events=("end",)):
        if el.tag in ("link", "joint"):
            el.clear()


def run(repeat: int) -> dict[str, Any]:
    rows, records = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for shape in ("comment", "visuals"):
            for mb in SIZES_MB:
                path = _padded(Path(tmp) / f"{shape}_{mb}.urdf", shape, mb)
                pin_s, _ = time_call(lambda p=path: pin.buildModelFromUrdf(str(p)), repeat)
                scan_s, _ = time_call(lambda p=path: urdf_file.scan_urdf(p), repeat)
                load_s, _ = time_call(lambda p=path: fjmanip.load_robot(p), repeat)
                naive: dict[str, float] | None = None
                if shape == "visuals" or mb <= _NAIVE_LIMIT_MB:
                    naive, _ = time_call(lambda p=path: _naive(p), 1)
                size = path.stat().st_size / 2**20
                rows.append([
                    shape, f"{size:.0f}", pin_s["median"], scan_s["median"],
                    naive["median"] if naive else "-", load_s["median"],
                ])  # fmt: skip
                records.append({
                    "shape": shape, "mebibytes": size, "pinocchio": pin_s, "fjmanip_scan": scan_s,
                    "naive_iterparse": naive, "load_robot": load_s,
                })  # fmt: skip
                path.unlink()
    print(table(
        ["padding", "size (MiB)", "Pinocchio (s)", "fjmanip pass (s)", "iterparse (s)",
         "load_robot (s)"], rows,
    ))  # fmt: skip
    return {"files": records, "summary": stats([r[3] / r[2] for r in rows])}
