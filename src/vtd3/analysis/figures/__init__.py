"""Every figure of the workflow, one module per stage it shows; all are written by `common.save`."""
