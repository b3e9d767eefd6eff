# An existing scheduler (`dask scheduler` + `dask worker tcp://...:8786 --nthreads 1`); workers
# must see the store root path and the checkpoint paths the flow passes them.
type: dask
address: tcp://127.0.0.1:8786
