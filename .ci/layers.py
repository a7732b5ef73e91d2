#!/usr/bin/env python3
"""Checks that src/'s top-level modules depend on each other only in the direction lib.rs
states: its line `//! Layers: a → b → …` lists them from the top, and a module may use
(`crate::name`) only the modules after it. Prints each offending use and exits 1."""
import pathlib
import re
import sys

src = pathlib.Path(__file__).resolve().parent.parent / "src"
lib = (src / "lib.rs").read_text()
line = re.search(r"^//! Layers: (.*)$", lib, re.M)
if not line:
    sys.exit("lib.rs states no `//! Layers:` line")
layers = [re.sub(r"[`\s]", "", m) for m in line.group(1).rstrip(".").split("→")]
declared = set(re.findall(r"^pub mod (\w+);", lib, re.M))
if set(layers) != declared:
    sys.exit(f"lib.rs's layers {sorted(layers)} are not its modules {sorted(declared)}")
rank = {m: i for i, m in enumerate(layers)}
bad = []
for path in sorted(src.rglob("*.rs")):
    rel = path.relative_to(src)
    module = rel.parts[0].removesuffix(".rs")
    if module not in rank:
        continue
    for n, text in enumerate(path.read_text().splitlines(), 1):
        if text.lstrip().startswith("//"):
            continue
        for used in re.findall(r"\bcrate::(\w+)", text):
            if used in rank and used != module and rank[used] < rank[module]:
                bad.append(f"src/{rel}:{n}: {module} uses {used}, a layer above it")
for b in bad:
    print(b)
if bad:
    sys.exit(1)
print(f"layers: {len(layers)} modules, every use points down ({' → '.join(layers)})")
