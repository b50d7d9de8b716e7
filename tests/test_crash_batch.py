"""check_batch's input handling: what check rejects, check_batch rejects row by row; any array
layout reaches the compiled kernel as one type; memory stays bounded by the chunk."""

import os
import subprocess
import sys
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
from conftest import KERNELS

import closure
from closure.batch import driver as batch
from closure.batch.driver import INVALID

ROOT = Path(__file__).resolve().parents[1]


def random_rows(n, d, seed=0):
    rng = np.random.default_rng(seed)
    return rng.standard_normal((n, 3, d)), rng.standard_normal((n, 3, d))


def test_int64_above_2_to_53_is_invalid_not_rounded():
    # check rejects 2^53 + 1 (no float holds it); check_batch rounded it to 2^53 and decided
    P = np.array([[[0, 0, 0], [4, 0, 0], [0, 4, 0]]] * 4, dtype=np.int64)
    N = np.array([[[1, 1, 0], [-1, 1, 0], [0, -1, 1]]] * 4, dtype=np.int64)
    P[2, 1, 0] = 2 ** 53 + 1
    with pytest.raises(closure.InvalidGrasp):
        closure.check(P[2], N[2], 0.5)
    with pytest.raises(closure.InvalidGrasp, match="row 2"):
        closure.check_batch(P, N, 0.5)
    codes = closure.check_batch(P, N, 0.5, on_invalid="code")
    assert codes[2] == INVALID
    assert list(codes[[0, 1, 3]]) == [closure.check(P[0], N[0], 0.5).verdict] * 3
    # the integer type's ends: -2^63 is a float, 2^63 - 1 is not (it rounds up)
    P[0, 1, 0], P[1, 1, 0] = -(2 ** 63), 2 ** 63 - 1
    codes = closure.check_batch(P, N, 0.5, on_invalid="code")
    assert codes[0] != INVALID and codes[1] == INVALID
    U = np.abs(P[[0, 3]]).astype(np.uint64)
    U[1, 1, 0] = 2 ** 64 - 1
    assert list(closure.check_batch(U, N[:2], 0.5, on_invalid="code") == INVALID) == [False, True]


def test_longdouble_values_float64_does_not_hold_are_invalid():
    P, N = random_rows(6, 3, seed=1)
    L = P.astype(np.longdouble)
    assert np.array_equal(closure.check_batch(L, N, 0.5), closure.check_batch(P, N, 0.5))  # exact: fine
    if np.finfo(np.longdouble).nmant <= 52:
        pytest.skip("longdouble is float64 on this platform")
    L[4, 1, 2] = np.longdouble(1) + np.longdouble(2) ** -60
    with pytest.raises(closure.InvalidGrasp, match=r"row 4: points.* no float64 holds exactly"):
        closure.check_batch(L, N, 0.5)
    codes = closure.check_batch(L, N, 0.5, on_invalid="code")
    assert (codes == INVALID).tolist() == [False, False, False, False, True, False]
    mu = np.full(6, np.longdouble(0.5))
    mu[1] += np.longdouble(2) ** -60
    assert (closure.check_batch(P, N, mu, on_invalid="code") == INVALID).tolist() == [False, True] + [False] * 4


def test_every_bad_row_is_invalid_and_the_rest_decided():
    # with on_invalid="code" no row stops the batch: each kind of bad row, next to good ones, in
    # every chunk position
    P, N = random_rows(12, 3, seed=2)
    M = np.full((12, 3), 0.5)
    P[1, 0, 0] = np.nan
    N[3, 2] = 0.0
    M[5, 1] = -1.0
    P[7, 2, 1] = np.inf
    M[9, 0] = np.nan
    bad = [1, 3, 5, 7, 9]
    for chunk in (1, 2, 5, 12):
        for kernel in KERNELS:
            codes = closure.check_batch(P, N, M, on_invalid="code", chunk=chunk, kernel=kernel)
            assert np.flatnonzero(codes == INVALID).tolist() == bad
            for k in set(range(12)) - set(bad):
                assert codes[k] == closure.check(P[k], N[k], M[k]).verdict
    with pytest.raises(closure.InvalidGrasp, match="row 1"):
        closure.check_batch(P, N, M, chunk=5)


def test_valid_extreme_rows_next_to_bad_ones():
    # rows that crashed the exact path (issue reproducers) decide inside a batch with bad rows
    P = np.array([[[-5e-324, 0, 0], [5e-324, 0, 0], [0, 5e-324, 0]],
                  [[0, -1e160, 0], [0, 0, 0], [1e-160, 0, 0]],
                  [[0, 0, 0], [1, 0, 0], [0, 1, 0]]])
    N = np.array([[[1, 0, 0], [-1, 0, 0], [0, -1, 0]],
                  [[2, 1, 2], [-2, 2, 1], [1, 1, 2]],
                  [[np.nan, 0, 0], [-1, 0, 0], [0, -1, 0]]])
    codes = closure.check_batch(P, N, 0.5, on_invalid="code")
    assert codes.tolist() == [closure.Verdict.FORCE_CLOSURE, closure.Verdict.NO_EQUILIBRIUM, INVALID]


@pytest.mark.numba
@pytest.mark.parametrize("d", [2, 3])
def test_read_only_and_strided_input_do_not_compile_another_kernel(d):
    # numba compiles one version per argument type (read-only arrays are a type of their own:
    # 138 s for the first check_batch on one); every chunk reaches the kernel as one type
    from closure.batch import numba_kernel as nb
    fn = nb.kernel_2d if d == 2 else nb.kernel_3d
    P, N = random_rows(300, d, seed=3)
    base = closure.check_batch(P, N, 0.5)
    before = list(fn.signatures)
    assert len(before) == 1
    ro_P, ro_N = P.copy(), N.copy()
    ro_P.setflags(write=False)
    ro_N.setflags(write=False)
    ro_mu = np.full(300, 0.5)
    ro_mu.setflags(write=False)
    strided = np.zeros((300, 3, 2 * d))
    strided[:, :, ::2] = P
    fortran = np.asfortranarray(P)
    big_endian = P.astype(">f8")
    for args in [(ro_P, ro_N, ro_mu), (strided[:, :, ::2], N, 0.5), (fortran, N, 0.5), (big_endian, N, 0.5),
                 (P.astype(np.float32), N.astype(np.float16), np.float32(0.5)),
                 (np.broadcast_to(P[:1], P.shape), N, 0.5)]:
        assert closure.check_batch(*args, chunk=97).shape == (300,)
        assert fn.signatures == before
    for args in [(ro_P, ro_N, ro_mu), (strided[:, :, ::2], N, 0.5), (fortran, N, 0.5), (big_endian, N, 0.5)]:
        assert np.array_equal(closure.check_batch(*args), base)
    assert np.array_equal(closure.check_batch(P.astype(np.float32), N, 0.5),
                          closure.check_batch(P.astype(np.float32).astype(float), N, 0.5))


@pytest.mark.numba
def test_float32_input_is_converted_chunk_by_chunk():
    # a float32 batch was copied whole to float64 first (1e7 rows: +1.4 GB); now one chunk at a time
    n, chunk = 100_000, 5_000
    P, N = random_rows(n, 3, seed=4)
    P32, N32 = P.astype(np.float32), N.astype(np.float32)
    mu = np.full((n, 3), 0.5, dtype=np.float32)
    del P, N
    closure.check_batch(P32[:10], N32[:10], mu[:10])  # kernels loaded before measuring
    tracemalloc.start()
    try:
        closure.check_batch(P32, N32, mu, chunk=chunk, kernel="numba")
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    whole_copy = n * 9 * 8  # one (n, 3, 3) float64 array
    assert peak < whole_copy / 2, (peak, whole_copy)


def _python(code, **env):
    return subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=600,
                          env={**os.environ, **env})


@pytest.mark.numba
def test_cold_cache_is_detected(tmp_path):
    # a fresh NUMBA_CACHE_DIR has no compiled kernel: the first check_batch would compile (minutes)
    code = ("import numpy as np\nfrom closure.batch import driver as batch, numba_kernel as nb\n"
            "a = (np.zeros((1, 3, 3)),) * 2 + (np.zeros((1, 3)), np.zeros(1, np.int8),\n"
            "     np.zeros(1, bool), np.zeros(1, bool), np.zeros(1, np.int8))\n"
            "print(batch._cache_is_cold(nb.kernel_3d, a))")
    cold = _python(code, NUMBA_CACHE_DIR=str(tmp_path))
    assert cold.stdout.strip() == "True", cold.stderr
    warm = _python(code)  # this checkout's cache: the tests above compiled (or loaded) the 3-D kernel
    assert warm.stdout.strip() == "False", warm.stderr


def test_no_note_when_the_cache_is_warm():
    closure.check_batch(*random_rows(2, 3), 0.5)
    run = _python("import numpy as np, closure\n"
                  "closure.check_batch(np.random.rand(5, 3, 3), np.random.rand(5, 3, 3), 0.5)\n"
                  "closure.check_batch(np.random.rand(5, 3, 3), np.random.rand(5, 3, 3), 0.5)")
    assert run.returncode == 0 and run.stderr == "", run.stderr


@pytest.mark.numba
def test_compile_note_once_per_process_and_kernel(monkeypatch, capsys):
    # cold (as numba's cache index says) and not yet loaded in this process: one line on stderr
    class Fresh:
        signatures: list = []

    monkeypatch.setattr(batch, "_noted", set())
    monkeypatch.setattr(batch, "_cache_is_cold", lambda fn, args: True)
    for _ in range(3):
        batch._say_if_compiling(Fresh(), (), 3)
    note = "closure: compiling the batch kernels for 3-D grasps, once, about 20 seconds...\n"
    assert capsys.readouterr().err == note
    batch._say_if_compiling(Fresh(), (), 2)  # the planar kernel is a second compilation
    assert capsys.readouterr().err == note.replace("3-D", "2-D")
    monkeypatch.setattr(batch, "_noted", set())
    monkeypatch.setattr(batch, "_cache_is_cold", lambda fn, args: False)
    batch._say_if_compiling(Fresh(), (), 3)
    assert capsys.readouterr().err == ""


@pytest.mark.numba
@pytest.mark.parametrize("d", [2, 3])
def test_subnormal_scale_rows_are_rescaled_by_the_kernel(d):
    # the compiled kernel's exact power-of-two rescaling multiplied by 2.0**-e, which is no float
    # for subnormal rows (e down to -1073): they all went to the exact path
    rng = np.random.default_rng(15)
    P = rng.integers(-8, 9, size=(200, 3, d)) / 4
    N = rng.integers(-4, 5, size=(200, 3, d)).astype(float)
    N[np.all(N == 0, axis=2)] = 1.0
    base = closure.check_batch(P, N, 0.5)
    codes, decided = closure.check_batch(np.ldexp(P, -1040), np.ldexp(N, -1060), 0.5, return_filter=True,
                                         kernel="numba")
    assert np.array_equal(codes, base)
    _, decided_base = closure.check_batch(P, N, 0.5, return_filter=True, kernel="numba")
    assert decided.sum() == decided_base.sum()  # the same rows as at scale 1


@pytest.mark.numba
def test_a_cache_compiled_with_other_error_bounds_is_recompiled(tmp_path):
    # numba keys its cache by the kernel module's source only: kernels compiled before an edit of
    # closure.exact.roundoff must not keep the old constants. Simulated by compiling the constants
    # probe with a doubled U2 into a fresh cache, then loading it as a later process would.
    probe = ("import sys\nfrom closure.batch import driver, numba_kernel as nb\n"
             "driver._refresh_stale_cache(nb)\n"
             "print(tuple(nb.compiled_constants()) == tuple(nb.CONSTANTS))")
    edited = ("import closure.exact.roundoff as r\nr.U2 = 2 * r.U2\n"
              "from closure.batch import numba_kernel as nb\nprint(nb.compiled_constants()[-1] == r.U2)")
    first = _python(edited, NUMBA_CACHE_DIR=str(tmp_path))
    assert first.stdout.strip() == "True", first.stderr
    later = _python(probe, NUMBA_CACHE_DIR=str(tmp_path))
    assert later.returncode == 0 and later.stdout.strip() == "True", later.stderr
    assert later.stderr == batch.STALE_NOTE
    again = _python(probe, NUMBA_CACHE_DIR=str(tmp_path))  # the cache now agrees: no note
    assert again.stdout.strip() == "True" and again.stderr == "", again.stderr
