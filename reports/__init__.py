"""The pipeline: the paper's scenarios, tuning, simulation, figures, tables and the HTML report.

``reports`` is the only package that imports the others (``model``, ``fuzzy``, ``sso``). Its
subpackages are layers; a module imports only from its own subpackage and from the layers
below it (:data:`LAYERS`, which a test checks against every import)::

    cli                     the it2rrr command line
     |
    stages                  one module per subcommand
     |
    page                    the notebook, its template, HTML, prose, sections, figures
     |
    analyses                comparison tables, the beyond and realistic computations
     |
    paper   export   verify   study
     |        the paper's data, tables, claims and inconsistencies; the C export and its
     |        real-time budget; the Pinocchio check and the NumPy loop; the statistical study
    records                 typed build records, a build folder read back
     |
    control                 the controller registry, the control laws, the simulators
     |
    config   optimizers     the scenario file, tuning settings, conditions, costs, units;
     |                      the optimizer registry
    files                   atomic writes, file names, result tables, provenance, sources

Layers on one line do not import each other.
"""

#: The layers of ``reports``, lowest first; a module may import its own subpackage and the
#: subpackages of lower layers only (``cli`` is the module ``reports/cli.py``).
LAYERS: tuple[tuple[str, ...], ...] = (
    ("files",),
    ("config", "optimizers"),
    ("control",),
    ("records",),
    ("paper", "export", "verify", "study"),
    ("analyses",),
    ("page",),
    ("stages",),
    ("cli",),
)
