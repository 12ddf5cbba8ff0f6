"""slabfarm: a Python client for a slabfarm render farm (docs/python-client.md).

    import slabfarm
    c = slabfarm.Client("tcp://127.0.0.1:7450")
    job = c.submit("shot.toml")
    print(job.wait()["state"])
"""

from .client import Client
from .errors import FarmError
from .job import Job

__all__ = ["Client", "FarmError", "Job"]
__version__ = "0.1.0"
