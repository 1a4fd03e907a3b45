# filled in by the owner of tests/pipeline
