"""A tbus sweep on a Slurm cluster through dask-jobqueue (an example, not tested
here: it needs a cluster). The same `tbus.sweep` call runs on a laptop with
`distributed.LocalCluster()` instead of `SLURMCluster`.

    pip install ./python dask-jobqueue      # on the login node, in a shared venv
    python dask_slurm.py                    # submits the workers as Slurm jobs
"""

from dask_jobqueue import SLURMCluster  # PBSCluster has the same interface
from distributed import Client

import tbus

cluster = SLURMCluster(
    queue="compute",          # your partition
    cores=8,                  # per job
    processes=8,              # one single-threaded Dask worker per core
    memory="16GB",
    walltime="01:00:00",
    job_extra_directives=["--account=myproject"],
)
cluster.scale(jobs=10)        # 10 Slurm jobs × 8 workers
client = Client(cluster)

# 200 speeds × 5 front dampings × 5 rear dampings = 5000 points.
grid = tbus.grid(
    {
        "speed": [20.0 + 0.3 * i for i in range(200)],
        "tyre_models.front.damping": [600.0, 800.0, 1000.0, 1200.0, 1400.0],
        "tyre_models.rear.damping": [600.0, 800.0, 1000.0, 1200.0, 1400.0],
    }
)
result = tbus.sweep(grid, models="linear", executor=client)
df = result.to_pandas()
print(df.groupby("status").size())
df.to_csv("sweep.csv", index=False)
client.close()
cluster.close()
