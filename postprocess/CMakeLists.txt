# postprocess/ has no code yet: see postprocess/README.md
