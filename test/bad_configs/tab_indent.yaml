# expect: 4:6: error: YAML syntax
schema_version: 1
engine:
	name: a
