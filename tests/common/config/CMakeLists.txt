# filled in by the owner of tests/common/config
