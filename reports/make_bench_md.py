import json, sys
sys.path.insert(0, str(__import__('pathlib').Path(__file__).resolve().parent.parent))
from closure.bench import table
res = json.load(open(__import__('pathlib').Path(__file__).resolve().parent / 'bench.json'))
w = res["workloads"]
b3 = w["3d-random"]["methods"]["check_batch"]["grasps_per_second"]
b2 = w["2d-random"]["methods"]["check_batch"]["grasps_per_second"]
nd = w["near-degenerate"]["methods"]["plain-float"]["wrong"]
txt = f"""# Benchmark: every method on the same workloads, one run

Command (one process, one run; timings vary between runs, verdict counts do not):

    closure bench --n 1000000 --sample 200 --json reports/bench.json
    python reports/make_bench_md.py   # this page, from the JSON

Machine: 2-core AMD EPYC virtual machine (x86_64), {res['machine']['platform']}, Python
{res['machine']['python']}; numba kernel for check_batch. Rates are grasps per second; ratios are
to check_batch in the same run; the last four columns compare each answer with check_batch's
certified verdict (for oracles: agree, UNKNOWN inside their band, expected by their declared
approximation, wrong).

{table(res)}

## Reading it

* check_batch: {b3:.3g} certified grasps/s on the 3-D random workload in this run, short of the
  5e6 target (and of the 2e7 goal), and {b2:.3g} on the 2-D one. 2-D is *slower* than 3-D, short of what is
  asked: every random 2-D grasp with friction needs the full 15-candidate point test, while
  most random 3-D grasps stop once the contact plane is seen to miss two friction cones.
* The float filter decides every random row. On the paper's cube it decides 97%: triples with
  two contacts on one face have signs that are exactly zero, which the kernel's simple bounds
  cannot certify, so about 3% of the cube goes to the exact path and dominates the cube's time.
* plain-float, the same algorithm without error bounds, is wrong on {nd} of the 100
  near-degenerate rows (exactly marginal squeezes moved by a few ulps); check_batch is never
  wrong and takes the exact path there (about half a second a row).
* The paper's literal procedure is wrong on some random 3-D and cube grasps: two-finger
  squeezes next to a contact whose friction cone misses the contact plane, which its points
  B_jk never produce (see the corpus in reports/cases/).
* The "x check_batch" column of the slow methods compares a Python loop over a small sample
  with the compiled batch. Per grasp on the 3-D random workload check_batch is about 10^4
  times faster than the qhull and SOCP oracles; on the 2-D one about 470 times faster than
  the hull oracle (whose 2-D hulls are tiny) and 1700 times faster than the SOCP: the 1000x
  target is missed against the 2-D hull.
"""
open(__import__('pathlib').Path(__file__).resolve().parent / 'bench.md', 'w').write(txt)
print('wrote reports/bench.md')
