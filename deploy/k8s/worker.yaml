# Stateless workers: each dials the server's Service, says how many simulations it runs at once,
# and pulls tasks. Scale freely (kubectl scale deployment/bha-worker --replicas=N, or hpa.yaml);
# a worker removed mid-generation hands back its leases, or they expire and are re-dispatched.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: bha-worker
  labels:
    app.kubernetes.io/name: bha-worker
    app.kubernetes.io/part-of: bha
spec:
  replicas: 4
  selector:
    matchLabels:
      app.kubernetes.io/name: bha-worker
  template:
    metadata:
      labels:
        app.kubernetes.io/name: bha-worker
        app.kubernetes.io/part-of: bha
    spec:
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
      terminationGracePeriodSeconds: 30   # SIGTERM: the worker returns unfinished leases
      containers:
        - name: worker
          image: bha:latest
          imagePullPolicy: IfNotPresent
          command: ["bha-worker"]
          # The pod's name names the worker in the server's log.
          args: ["--server", "http://bha-server:50051", "--threads", "2", "--name", "$(POD_NAME)"]
          env:
            - name: POD_NAME
              valueFrom:
                fieldRef:
                  fieldPath: metadata.name
            - name: BHA_TOKEN
              valueFrom:
                secretKeyRef:
                  name: bha-token
                  key: token
          resources:
            requests:
              cpu: "2"          # matches --threads
              memory: 128Mi
            limits:
              cpu: "2"
              memory: 512Mi
