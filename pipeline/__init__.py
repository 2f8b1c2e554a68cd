"""ClimbTime: climbing movement from video to physics.

One subpackage per pipeline stage (``video``, ``wall``, ``pose2d``, ``contacts``, ``keyposes``,
``trajectory``, ``dynamics``, ``timing``, ``report``), the shared physics core (``body``,
``dynamics``), the artefact cache (``cache``), typed configs (``config``) and the CLI (``cli``).
"""

__version__ = "0.1.0"
