"""Read GraspForge datasets (docs/DATASET.md, layout 2.0) from Python.

    import graspforge
    ds = graspforge.open("out/")                  # reads only dataset.json
    view = ds.objects[0].views[0]                 # the object's label file is read here
    depth = view.depth()                          # H x W float32 metres, 0 = no return
    for g in view.grasps():                       # camera frame, visible contacts only
        print(g.candidate, g.width, g.metrics["epsilon"], g.contacts[:, 2])
"""

from .dataset import (Camera, Candidates, Dataset, DatasetError, DatasetObject, Grasp, View,
                      ViewDataset, open, read_labels)
from ._exr import ExrError, read_exr, read_exr_channel

__version__ = "0.1.0"

__all__ = ["Camera", "Candidates", "Dataset", "DatasetError", "DatasetObject", "ExrError",
           "Grasp", "View", "ViewDataset", "open", "read_exr", "read_exr_channel", "read_labels"]
