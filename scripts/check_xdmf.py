#!/usr/bin/python3
"""Checks an XDMF index against its HDF5 files: every DataItem points at an existing dataset of exactly the
stated shape and type (ParaView's Xdmf3 reader crashes on a mismatch). Usage: check_xdmf.py FILE.xdmf|DIR (a run folder: its snapshots.xdmf and contacts.xdmf)"""
import os
import sys
import xml.etree.ElementTree as ET

import h5py
import numpy as np


def check(xdmf_path):
    """Returns a list of problems (empty when the index is consistent)."""
    problems = []
    root = ET.parse(xdmf_path).getroot()
    if root.tag != "Xdmf" or root.get("Version") != "3.0":
        problems.append("root is not <Xdmf Version=\"3.0\">")
    base = os.path.dirname(os.path.abspath(xdmf_path))
    for grid in root.iter("Grid"):
        if grid.get("GridType") != "Uniform":
            continue
        name = grid.get("Name")
        topology = grid.find("Topology")
        n_elements = int(topology.get("NumberOfElements")) if topology is not None else None
        per_element = int(topology.get("NodesPerElement", "1")) if topology is not None else 1
        # Each DataItem: file and dataset exist, shape and type as stated; the geometry has a node per
        # element's node (the disks: one each; a contact's line: its two ends), the rest a row per element.
        geometry_items = set(id(i) for g in grid.iter("Geometry") for i in g.iter("DataItem"))
        for item in grid.iter("DataItem"):
            rows = n_elements * per_element if id(item) in geometry_items and n_elements is not None else n_elements
            where = f"{name}: {item.text.strip()}"
            if item.get("Format") != "HDF":
                problems.append(f"{where}: Format is not HDF")
                continue
            file_name, _, dataset = item.text.strip().partition(":")
            path = os.path.join(base, file_name)
            if not os.path.exists(path):
                problems.append(f"{where}: missing file {path}")
                continue
            with h5py.File(path, "r") as f:
                if dataset not in f:
                    problems.append(f"{where}: missing dataset")
                    continue
                data = f[dataset]
                dims = tuple(int(d) for d in item.get("Dimensions").split())
                if data.shape != dims:
                    problems.append(f"{where}: shape {data.shape} but Dimensions {dims}")
                kind = "i" if item.get("NumberType") == "Int" else "f"
                if data.dtype.kind != kind or data.dtype.itemsize != int(item.get("Precision")):
                    problems.append(f"{where}: dtype {data.dtype} but {item.get('NumberType')}{item.get('Precision')}")
                if rows is not None and dims[0] != rows:
                    problems.append(f"{where}: {dims[0]} rows, expected {rows}")
                if dataset.endswith("/connectivity") and not np.array_equal(data[()].ravel(), np.arange(data.size)):
                    problems.append(f"{where}: connectivity is not 0..N-1")
    return problems


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    target = sys.argv[1]
    # a run folder: its snapshots.xdmf and, when it has one, contacts.xdmf
    targets = [target]
    if os.path.isdir(target):
        targets = [os.path.join(target, name) for name in ("snapshots.xdmf", "contacts.xdmf")
                   if name == "snapshots.xdmf" or os.path.exists(os.path.join(target, name))]
    failed = False
    for path in targets:
        problems = check(path)
        for p in problems:
            print(p, file=sys.stderr)
        times = sum(1 for _ in ET.parse(path).getroot().iter("Time"))
        print(f"{path}: {times} snapshots, {'OK' if not problems else f'{len(problems)} problems'}")
        failed = failed or bool(problems)
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
