dt: !!python/object/apply:os.system ["echo hi"]
