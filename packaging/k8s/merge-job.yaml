# The merge of a sharded GraspForge export (docs/CLUSTER.md): combines /data/out/shards/0 ...
# /data/out/shards/N-1 into /data/out/dataset. Apply it once the shard Job has completed:
#   kubectl wait --for=condition=complete --timeout=24h job/graspforge-shards
#   kubectl apply -f packaging/k8s/merge-job.yaml
# GF_SHARDS must equal the shard Job's completions. The shards are listed explicitly, so a
# missing one is named by `graspforge merge` instead of silently left out.
apiVersion: batch/v1
kind: Job
metadata:
  name: graspforge-merge
  labels:
    app.kubernetes.io/name: graspforge
    app.kubernetes.io/component: merge
spec:
  completions: 1
  backoffLimit: 0
  template:
    metadata:
      labels:
        app.kubernetes.io/name: graspforge
        app.kubernetes.io/component: merge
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
          command: ["/bin/sh", "-c"]
          args:
            - |
              set --
              k=0
              while [ "$k" -lt "$GF_SHARDS" ]; do
                set -- "$@" "$GF_DATA/out/shards/$k"
                k=$(expr "$k" + 1)
              done
              exec graspforge merge "$GF_DATA/out/dataset" "$@"
          resources:
            requests:
              cpu: "1"
              memory: 1Gi
            limits:
              cpu: "1"
              memory: 2Gi
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: graspforge-data
