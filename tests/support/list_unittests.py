"""Prints the unittest ids (module.Class.test_method) of the given test files,
one per line, read with ast (nothing is imported): CMake adds one ctest entry
for each, so that ctest runs them in parallel and counts skips."""
import ast
import pathlib
import sys

for name in sys.argv[1:]:
    path = pathlib.Path(name)
    tree = ast.parse(path.read_text(), str(path))
    for node in tree.body:
        if not isinstance(node, ast.ClassDef):
            continue
        for item in node.body:
            if isinstance(item, ast.FunctionDef) and item.name.startswith("test"):
                print(f"{path.stem}.{node.name}.{item.name}")
