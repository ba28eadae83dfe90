"""Speed benchmarks, reported as ratios against a baseline measured in the same run: the
cases (``pardesign.app.bench_cases``) and the comparison of two runs
(``pardesign.app.bench_compare``)."""

from pardesign.app.bench_cases import (DYNAMICS_TRAJECTORY, LINK_STIFFNESS_CASES, OPTIMIZATION_CASES, closure_case,
                                       dynamics_case, generic_index_case, global_index_case, link_stiffness_case, machine,
                                       median_time, optimization_case, optimize_against_map_case, remeasure, run,
                                       stiffness_case, sweep_case, trajectory_constraint_case)
from pardesign.app.bench_compare import (RATIO_DROP, REMEASURE, SCHEMA, VALUE_TOLERANCE, compare, document_problems,
                                         ratio_regressions)

__all__ = ["DYNAMICS_TRAJECTORY", "LINK_STIFFNESS_CASES", "OPTIMIZATION_CASES", "RATIO_DROP", "REMEASURE", "SCHEMA", "VALUE_TOLERANCE",
           "closure_case", "compare", "document_problems", "dynamics_case", "generic_index_case", "global_index_case",
           "link_stiffness_case", "machine", "median_time", "optimization_case", "optimize_against_map_case", "ratio_regressions",
           "remeasure", "run", "stiffness_case", "sweep_case", "trajectory_constraint_case"]
