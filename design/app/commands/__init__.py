"""One module per command of the command line; each has ``add_arguments(parser)`` and
``run(args) -> int``. ``COMMANDS`` names them with their one-line help, so that the
command line imports only the module of the command it runs (``--help`` and ``list``
start without loading the numerical libraries)."""

COMMANDS: dict[str, tuple[str, str]] = {
    "list": ("listing", "mechanisms, their design parameters and task coordinates"),
    "analyze": ("analyze", "loop closure, mobility, Jacobian and singularities at a pose"),
    "modes": ("modes", "the assembly and working modes found at a pose, with their signatures"),
    "check": ("check", "consistency checks of a declaration: home closed, mobility, twin = Pinocchio, closed form, Jacobians"),
    "map": ("mapping", "design map (global indices over design parameters) or workspace map (local indices)"),
    "show": ("show", "3-D drawing of the mechanism at a pose"),
    "dynamics": ("dynamics", "closed-chain inverse dynamics along a trajectory: CSV and plots"),
    "stiffness": ("stiffness", "Cartesian stiffness at a pose: principal stiffnesses, deflection under a wrench"),
    "export": ("export", "write the mechanism as MJCF (bodies, inertias, joints with limits, actuators, closures) at a pose"),
    "certify": ("certify", "certified workspace of one design: sub-boxes proved, violated or undecided (interval analysis)"),
    "optimize": ("optimize", "optimal design: IPOPT with exact gradients, multistart, or a grid search"),
    "sweep": ("sweep", "N-D design sweep on Dask into a chunked Zarr store (resumable)"),
    "reproduce": ("reproduce", "regenerate the maps, tables and pictures of results/"),
    "bench": ("bench", "speed benchmarks as ratios against an in-run baseline"),
}
"""Command name -> (module in ``pardesign.app.commands``, one-line help)."""
