# Overlay with the paper's own sizes (Table 2, YOLOv8l, 1280x720, 300 epochs), for a GPU:
#   snakemake --cores 8 --configfile config/paper.yaml
camera:
  width: 1280
  height: 720
