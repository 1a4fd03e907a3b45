# filled in by the owner of common/config
