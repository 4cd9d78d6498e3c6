# The shared token workers present to the server. Replace the value before applying, e.g.
#   kubectl create secret generic bha-token --from-literal=token="$(openssl rand -hex 16)"
apiVersion: v1
kind: Secret
metadata:
  name: bha-token
  labels:
    app.kubernetes.io/part-of: bha
type: Opaque
stringData:
  token: change-me-to-a-long-random-string
