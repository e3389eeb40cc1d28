# The shards of a GraspForge export as one Kubernetes Indexed Job (docs/CLUSTER.md): pod K of N
# exports the objects whose index in the sorted input list is K mod N into /data/out/shards/K.
# N is written twice, as spec.completions and as GF_SHARDS (the command's --shard K/N); change
# both together, and GF_SHARDS in merge-job.yaml too. parallelism bounds how many shards run at
# once. A failed pod is replaced by one with the same index; --resume makes it skip the objects
# its predecessor already finished.
apiVersion: batch/v1
kind: Job
metadata:
  name: graspforge-shards
  labels:
    app.kubernetes.io/name: graspforge
    app.kubernetes.io/component: shards
spec:
  completionMode: Indexed
  completions: 3
  parallelism: 3
  backoffLimit: 6
  # A bad config or output (status 2) fails the same way on every retry: stop at once.
  podFailurePolicy:
    rules:
      - action: FailJob
        onExitCodes:
          containerName: graspforge
          operator: In
          values: [2]
  template:
    metadata:
      labels:
        app.kubernetes.io/name: graspforge
        app.kubernetes.io/component: shards
    spec:
      restartPolicy: Never
      containers:
        - name: graspforge
          image: graspforge:latest
          imagePullPolicy: IfNotPresent
          env:
            - name: GF_SHARDS
              value: "3"
            - name: GF_DATA
              value: /data
            # --jobs follows the CPU limit (rounded up to whole CPUs).
            - name: GF_JOBS
              valueFrom:
                resourceFieldRef:
                  containerName: graspforge
                  resource: limits.cpu
                  divisor: "1"
          # JOB_COMPLETION_INDEX is set by the Job controller in every pod of an Indexed Job.
          # graspforge's status 1 means some objects failed: the shard is complete, the merge
          # lists them, so the pod succeeds.
          command: ["/bin/sh", "-c"]
          args:
            - |
              graspforge --headless --config "$GF_DATA/job.json" --input "$GF_DATA/meshes" \
                --output "$GF_DATA/out/shards/$JOB_COMPLETION_INDEX" \
                --shard "$JOB_COMPLETION_INDEX/$GF_SHARDS" --resume --jobs "$GF_JOBS"
              rc=$?
              if [ "$rc" -eq 1 ]; then
                echo "shard $JOB_COMPLETION_INDEX/$GF_SHARDS: some objects failed; the merge lists them" >&2
                exit 0
              fi
              exit "$rc"
          resources:
            requests:
              cpu: "2"
              memory: 1Gi
            limits:
              cpu: "2"
              memory: 2Gi
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: graspforge-data
