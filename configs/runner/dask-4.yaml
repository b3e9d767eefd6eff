type: dask
n_workers: 4
