# A pod that only holds the shared volume open, to copy inputs in and the dataset out
# (docs/CLUSTER.md):
#   kubectl apply -f packaging/k8s/data-pod.yaml
#   kubectl cp job.json graspforge-data:/data/job.json
#   kubectl cp meshes graspforge-data:/data/meshes
#   kubectl cp graspforge-data:/data/out/dataset ./dataset
#   kubectl delete pod graspforge-data
apiVersion: v1
kind: Pod
metadata:
  name: graspforge-data
  labels:
    app.kubernetes.io/name: graspforge
    app.kubernetes.io/component: data
spec:
  restartPolicy: Never
  containers:
    - name: data
      image: debian:12-slim
      command: ["sleep", "infinity"]
      volumeMounts:
        - name: data
          mountPath: /data
  volumes:
    - name: data
      persistentVolumeClaim:
        claimName: graspforge-data
