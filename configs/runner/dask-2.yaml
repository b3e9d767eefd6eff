# A temporary dask.distributed LocalCluster: one single-threaded worker process per trial slot
type: dask
n_workers: 2
