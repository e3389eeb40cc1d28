# Shared storage for a sharded GraspForge export on Kubernetes (docs/CLUSTER.md): every shard pod
# and the merge pod mount it at /data and read /data/job.json and /data/meshes/, write
# /data/out/shards/K and /data/out/dataset. Pods of one Job run on several nodes at once, so the
# claim needs ReadWriteMany: pick a storage class that offers it (NFS, CephFS, EFS, Filestore,
# Azure Files, ...) and a size for the inputs plus the dataset.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: graspforge-data
  labels:
    app.kubernetes.io/name: graspforge
spec:
  accessModes:
    - ReadWriteMany
  resources:
    requests:
      storage: 100Gi
  # storageClassName: nfs-client
