# A dask.distributed cluster (pip install "aga-studio[dask]"): by default a LocalCluster of
# run.workers processes on this machine; executor.address=tcp://HOST:8786 for an existing one
# (scheduler: `dask scheduler`; workers: `dask worker tcp://HOST:8786`). Rows are bit-identical
# to executor=local. run.evaluation_timeout_s is not enforced on dask workers. The items go
# in chunks of about task_s seconds of work, a task each (0: one item a task).
plugin: dask
address: null
connect_timeout_s: 10
task_s: 0.25
