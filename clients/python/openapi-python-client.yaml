# Configuration of openapi-python-client for the gg-attitude spec (docs/clients.md):
#   openapi-python-client generate --path openapi/openapi.json --meta none \
#     --config clients/python/openapi-python-client.yaml --output-path gg_attitude_client
# The generator knows JSON, text/* and application/octet-stream bodies only; every other body this
# service sends (tables, pictures) is bytes, declared as a binary schema, so it is read as a file.
post_hooks: []  # no ruff run on the generated code: nothing depends on its formatting
content_type_overrides:
  text/csv: application/octet-stream
  application/x-ndjson: application/octet-stream
  application/vnd.apache.arrow.stream: application/octet-stream
  application/vnd.apache.parquet: application/octet-stream
  image/png: application/octet-stream
  image/svg+xml: application/octet-stream
