"""The GLSL preprocessor (no GPU) and the program cache's error reporting (GPU)."""

import pytest

from lookdev.errors import ShaderError
from lookdev.render.shaderlib import ProgramCache, ProgramSpec, preprocess


@pytest.fixture
def tree(tmp_path):
    def write(name, text):
        path = tmp_path / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return tmp_path, write


def test_defines_and_prelude_follow_version_and_lines_are_restored(tree):
    root, write = tree
    write("main.frag", "#version 450 core\n#include \"a.glsl\"\nvoid main() {}\n")
    write("a.glsl", "float a() { return 1.0; }\n")
    src = preprocess("main.frag", {"FOO": 1}, ["uniform float u_x;"], root=root)
    lines = src.text.splitlines()
    assert lines[0] == "#version 450 core"
    assert lines[1] == "#define FOO 1"
    assert lines[2] == "uniform float u_x;"
    assert lines[3] == "#line 2 0"
    assert "#line 100001 1" in lines and "#line 3 0" in lines
    assert src.files == ["main.frag", "a.glsl"]


def test_each_file_is_included_once(tree):
    root, write = tree
    write("main.frag", '#version 450 core\n#include "a.glsl"\n#include "b.glsl"\n')
    write("a.glsl", '#include "b.glsl"\nfloat a;\n')
    write("b.glsl", "float b;\n")
    text = preprocess("main.frag", root=root).text
    assert text.count("float b;") == 1


def test_include_cycle_names_the_chain(tree):
    root, write = tree
    write("main.frag", '#version 450 core\n#include "a.glsl"\n')
    write("a.glsl", '#include "b.glsl"\n')
    write("b.glsl", '#include "a.glsl"\n')
    with pytest.raises(ShaderError, match=r"b.glsl:1: include cycle: main.frag -> a.glsl -> b.glsl -> a.glsl"):
        preprocess("main.frag", root=root)


def test_missing_include_names_file_and_line(tree):
    root, write = tree
    write("main.frag", '#version 450 core\n\n#include "nope.glsl"\n')
    with pytest.raises(ShaderError, match=r"main.frag:3: cannot include 'nope.glsl'"):
        preprocess("main.frag", root=root)


def test_entry_without_version_and_misplaced_version(tree):
    root, write = tree
    write("main.frag", "void main() {}\n")
    with pytest.raises(ShaderError, match="must start with #version"):
        preprocess("main.frag", root=root)
    write("v.frag", '#version 450 core\n#include "x.glsl"\n')
    write("x.glsl", "#version 330\n")
    with pytest.raises(ShaderError, match=r"x.glsl:1: #version is only allowed"):
        preprocess("v.frag", root=root)


def test_bad_define_name(tree):
    root, write = tree
    write("main.frag", "#version 450 core\n")
    with pytest.raises(ShaderError, match="invalid preprocessor define"):
        preprocess("main.frag", {"1BAD": 0}, root=root)


@pytest.mark.gpu
def test_compile_error_reports_the_users_file_and_line(tree, gl_ctx):
    root, write = tree
    write("v.vert", "#version 450 core\nvoid main() { gl_Position = vec4(0.0); }\n")
    write("f.frag", '#version 450 core\n#include "lib.glsl"\nout vec4 c;\nvoid main() { c = vec4(f()); }\n')
    write("lib.glsl", "float f() {\n    return 1.0;\n    undefined_name += 1.0;\n}\n")
    cache = ProgramCache(gl_ctx, root=root)
    with pytest.raises(ShaderError) as info:
        cache.get(ProgramSpec.of("v.vert", "f.frag"))
    assert "lib.glsl:3:" in str(info.value)
    assert cache.compile_count == 0


@pytest.mark.gpu
def test_cache_compiles_once_per_key(tree, gl_ctx):
    root, write = tree
    write("v.vert", "#version 450 core\nvoid main() { gl_Position = vec4(0.0); }\n")
    write("f.frag", "#version 450 core\nout vec4 c;\nvoid main() { c = vec4(X); }\n")
    cache = ProgramCache(gl_ctx, root=root)
    a = cache.get(ProgramSpec.of("v.vert", "f.frag", {"X": "1.0"}))
    assert cache.get(ProgramSpec.of("v.vert", "f.frag", {"X": "1.0"})) is a     # the spec is the key
    cache.get(ProgramSpec.of("v.vert", "f.frag", {"X": "2.0"}))
    assert cache.compile_count == 2
