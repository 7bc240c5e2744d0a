# openapi-python-client settings for the committed client in client/
project_name_override: topoctl-client
package_name_override: topoctl_client
post_hooks:
  - "ruff check . --fix-only --quiet --no-cache"
  - "ruff format . --quiet --no-cache"
