# The evolution server: one replica that runs the evolution, keeps its run directory on a
# persistent volume, and accepts workers on port 50051. It is restart-safe: a rescheduled pod
# continues the run from its last checkpoint (deploy/run-server.sh).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: bha-runs
  labels:
    app.kubernetes.io/part-of: bha
spec:
  accessModes: ["ReadWriteOnce"]
  resources:
    requests:
      storage: 1Gi
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: bha-server
  labels:
    app.kubernetes.io/name: bha-server
    app.kubernetes.io/part-of: bha
spec:
  replicas: 1            # one server per run; never more
  strategy:
    type: Recreate       # the run directory is written by one pod at a time
  selector:
    matchLabels:
      app.kubernetes.io/name: bha-server
  template:
    metadata:
      labels:
        app.kubernetes.io/name: bha-server
        app.kubernetes.io/part-of: bha
    spec:
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
        fsGroup: 10001
      terminationGracePeriodSeconds: 30   # SIGTERM: the server checkpoints and stops
      containers:
        - name: server
          image: bha:latest
          imagePullPolicy: IfNotPresent
          command: ["bha-run-server"]
          # Evolve arguments for the first start.
          args: ["--algorithm", "neat", "--morphology", "builtin:bender", "--generations", "200",
                 "--population", "50", "--seed", "0"]
          env:
            - name: BHA_TOKEN
              valueFrom:
                secretKeyRef:
                  name: bha-token
                  key: token
            - name: BHA_RUN_DIR
              value: /runs/neat-seed0
            - name: BHA_LISTEN
              value: 0.0.0.0:50051
            - name: BHA_LOCAL_WORKERS
              value: "0"
            - name: BHA_LEASE_TIMEOUT_MS # re-dispatch a task after 10 s without a heartbeat
              value: "10000"
            - name: BHA_KEEP_ALIVE       # stay up after the run: kubectl cp the results
              value: "1"
          ports:
            - name: grpc
              containerPort: 50051
          # Ready while the coordinator serves (grpc.health.v1, service bha.v1.Coordinator),
          # asked by the image's own probe command. No liveness probe: after the run the pod
          # stays up (BHA_KEEP_ALIVE) without serving, and restarting it would gain nothing.
          readinessProbe:
            exec:
              command: ["bha-server", "health", "--addr", "127.0.0.1:50051", "--timeout-ms", "2000"]
            initialDelaySeconds: 2
            periodSeconds: 10
            timeoutSeconds: 3
          resources:
            requests:
              cpu: 500m
              memory: 256Mi
            limits:
              cpu: "1"
              memory: 1Gi
          volumeMounts:
            - name: runs
              mountPath: /runs
      volumes:
        - name: runs
          persistentVolumeClaim:
            claimName: bha-runs
---
# Workers dial this Service. A ClusterIP Service balances connections, not requests; that is
# fine here because every worker holds one long-lived stream and pulls its own work.
apiVersion: v1
kind: Service
metadata:
  name: bha-server
  labels:
    app.kubernetes.io/part-of: bha
spec:
  selector:
    app.kubernetes.io/name: bha-server
  ports:
    - name: grpc
      port: 50051
      targetPort: grpc
