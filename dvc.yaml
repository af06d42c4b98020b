# The pipeline. Each stage is one `quadrl` command; deps list the library modules it imports, params its
# whole params.yaml section. Reports (text and images) are committed to git (cache: false); data, models
# and Rerun recordings live in the DVC cache.
stages:
  terrain:
    cmd: quadrl terrain --params params.yaml --out data/terrain --previews reports/terrain --recording data/recordings/terrain.rrd
    deps:
      - stages/terrain.py
      - stages/common.py
      - pipeline/params
      - pipeline/terrain
      - pipeline/files.py
      - pipeline/viz
    params:
      - terrain
    outs:
      - data/terrain
      - data/recordings/terrain.rrd
      - reports/terrain:
          cache: false
